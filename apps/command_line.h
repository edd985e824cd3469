#pragma once
// The `intentsim` command line: the CLI11 app with every registered subcommand (cmd_*.cc), built
// and parsed apart from running the work, so that argument parsing can be tested and fuzzed
// (tests/fuzz/cli_fuzz.cc) without simulating, training or rendering anything.

#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <ostream>
#include <utility>
#include <vector>

#include "command.h"

namespace intentsim::apps {

/// The app and the run function of each of its subcommands. Options parse into the run
/// functions' captured state, so it is neither copied nor moved.
struct CommandLine {
  CLI::App app;
  std::vector<std::pair<CLI::App*, CommandRun>> runs;
};

/// Builds the app with every registered subcommand, sorted by their order. Prints and runs
/// nothing.
std::unique_ptr<CommandLine> MakeCommandLine();

/// Parses `argv` into `cl`. Returns the exit code when parsing ends the command (help and version
/// printed to `out` with 0; a usage error printed to `err` as `intentsim <sub>: <what>; run
/// 'intentsim <sub> --help' for usage` with 2), nothing when a subcommand is to run.
std::optional<int> ParseCommandLine(CommandLine& cl, int argc, const char* const* argv,
                                    std::ostream& out, std::ostream& err);

/// Runs the parsed subcommand and returns its exit code: what it throws is printed to stderr as
/// `intentsim <sub>: <message>` (exit 1; 130 when interrupted; out of memory says so).
int RunParsed(CommandLine& cl);

}  // namespace intentsim::apps
