#include "command_line.h"

#include <algorithm>
#include <exception>
#include <iostream>
#include <new>
#include <string>

#include "intentsim/sim/body_names.h"
#include "output.h"

namespace intentsim::apps {
namespace {

struct Entry {
  int order;
  std::string name;
  std::string description;
  CommandSetup setup;
};

std::vector<Entry>& Registry() {
  static std::vector<Entry> entries;
  return entries;
}

}  // namespace

CommandRegistration::CommandRegistration(int order, std::string name, std::string description,
                                         CommandSetup setup) {
  Registry().push_back({order, std::move(name), std::move(description), std::move(setup)});
}

std::unique_ptr<CommandLine> MakeCommandLine() {
  auto cl = std::make_unique<CommandLine>();
  CLI::App& app = cl->app;
  app.description(
      "intentsim: a testbed for human intent prediction in the MoGaze room (Bullet scene, "
      "scripted and recorded humans with gaze, LSTM-ensemble predictors, OSMesa rendering)");
  app.name("intentsim");
  app.require_subcommand(1);
  app.set_version_flag("--version", "intentsim 0.1.0");
  auto entries = Registry();
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return a.order < b.order; });
  for (const Entry& e : entries) {
    CLI::App* sub = app.add_subcommand(e.name, e.description);
    cl->runs.emplace_back(sub, e.setup(sub));
  }
  return cl;
}

std::optional<int> ParseCommandLine(CommandLine& cl, int argc, const char* const* argv,
                                    std::ostream& out, std::ostream& err) {
  CLI::App& app = cl.app;
  // An unknown first word is a mistyped subcommand: CLI11 would say "A subcommand is required".
  if (argc > 1 && argv[1][0] != '-' &&
      std::none_of(cl.runs.begin(), cl.runs.end(),
                   [&](const auto& r) { return r.first->check_name(argv[1]); })) {
    err << "intentsim: unknown subcommand '" << sim::EchoValue(argv[1])
        << "'; hint: intentsim --help\n";
    return kExitUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e, out, err);
  } catch (const CLI::ParseError& e) {
    std::string sub;
    for (CLI::App* s : app.get_subcommands()) sub = " " + s->get_name();
    err << "intentsim" << sub << ": " << e.what() << "; run 'intentsim" << sub
        << " --help' for usage\n";
    return kExitUsage;
  }
  return std::nullopt;
}

int RunParsed(CommandLine& cl) {
  for (auto& [sub, run] : cl.runs) {
    if (!sub->parsed()) continue;
    try {
      return run();
    } catch (const Interrupted&) {
      std::cerr << "\nintentsim " << sub->get_name() << ": interrupted\n";
      return kExitInterrupted;  // outputs are already cleaned up, every thread has ended
    } catch (const std::bad_alloc& e) {
      // Streamed, not concatenated: nothing more is allocated. A plain std::bad_alloc says only
      // its class name; the physics engine's says how much it asked for (sim::World).
      std::cerr << "intentsim " << sub->get_name() << ": out of memory (" << e.what()
                << "); hint: free memory or raise the process's limit (ulimit -v)\n";
      return kExitUserError;
    } catch (const std::exception& e) {
      std::cerr << "intentsim " << sub->get_name() << ": " << e.what() << "\n";
      return kExitUserError;
    }
  }
  return kExitUsage;
}

}  // namespace intentsim::apps
