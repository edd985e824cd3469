// `intentsim check EPISODE.json...`: runs scripted regression episodes and their expectations on
// predictors; prints each expectation with pass/fail and the observed value; exits 1 on any miss.
#include <iostream>

#include "command.h"
#include "intentsim/sim/episode_check.h"

namespace intentsim::apps {
namespace {

struct CheckOptions {
  std::vector<std::string> episodes;
  bool quiet = false;
};

int RunCheck(const CheckOptions& o) {
  int failed_episodes = 0, expectations = 0, failed = 0;
  for (const std::string& path : o.episodes) {
    const sim::Episode episode = sim::Episode::Load(path);
    const sim::EpisodeResult result = sim::RunEpisode(episode, sim::DefaultPredictors(episode));
    if (!o.quiet || !result.passed()) std::cout << sim::FormatEpisodeResult(result);
    expectations += static_cast<int>(result.results.size());
    for (const auto& r : result.results) failed += r.passed ? 0 : 1;
    if (!result.passed()) ++failed_episodes;
  }
  std::cout << o.episodes.size() - failed_episodes << " of " << o.episodes.size()
            << " episodes passed; " << expectations - failed << " passed, " << failed
            << " failed\n";
  return failed == 0 ? 0 : kExitUserError;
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
