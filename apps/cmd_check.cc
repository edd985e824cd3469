// `intentsim check EPISODE.json...`: runs scripted regression episodes and their expectations on
// predictors; prints each expectation with pass/fail and the observed value; exits 1 on any miss.
#include <iostream>

#include "command.h"
#include "intentsim/sim/episode_check.h"
#include "output.h"

namespace intentsim::apps {
namespace {

struct CheckOptions {
  std::vector<std::string> episodes;
  bool quiet = false;
};

// Every episode is checked and each error reported with its file: one broken episode among
// many must not hide the others' results, and "EpisodeSpec::script[0]: ..." alone named no file.
int RunCheck(const CheckOptions& o) {
  int failed_episodes = 0, expectations = 0, failed = 0, errors = 0;
  for (const std::string& path : o.episodes) {
    auto report = [&](const std::exception& e) {
      const std::string what = e.what();
      std::cerr << "intentsim check: "
                << (what.find(path) == std::string::npos ? "episode " + path + ": " : "") << what
                << "\n";
      ++errors;
      ++failed_episodes;
    };
    sim::EpisodeResult result;
    try {
      const sim::Episode episode = sim::Episode::Load(path);
      result = sim::RunEpisode(episode, sim::DefaultPredictors(episode));
    } catch (const Interrupted&) {
      throw;
    } catch (const std::logic_error& e) {  // std::invalid_argument: the episode is wrong
      report(e);
      continue;
    } catch (const std::runtime_error& e) {  // I/O: the episode or a scene or model it names
      report(e);
      continue;
    }
    if (!o.quiet || !result.passed()) std::cout << sim::FormatEpisodeResult(result);
    expectations += static_cast<int>(result.results.size());
    for (const auto& r : result.results) failed += r.passed ? 0 : 1;
    if (!result.passed()) ++failed_episodes;
  }
  std::cout << o.episodes.size() - failed_episodes << " of " << o.episodes.size()
            << " episodes passed; " << expectations - failed << " passed, " << failed << " failed";
  if (errors > 0) std::cout << "; " << errors << " episodes could not be run (errors above)";
  std::cout << "\n";
  return failed == 0 && errors == 0 ? 0 : kExitUserError;
}

const CommandRegistration kCheck(
    70, "check", "Run scripted regression episodes and their expectations (non-zero on a miss)",
    [](CLI::App* sub) {
      auto o = std::make_shared<CheckOptions>();
      sub->add_option("episodes", o->episodes, "episode files (scenes/episodes/*.json)")
          ->required()
          ->check(CLI::ExistingFile);
      sub->add_flag("--quiet", o->quiet, "print only failing episodes and the summary");
      return [o] { return RunCheck(*o); };
    });

}  // namespace
}  // namespace intentsim::apps
