// The `intentsim` command. Subcommands live in cmd_*.cc; command_line.cc builds, parses and
// dispatches them.
#include <iostream>
#include <memory>
#include <optional>

#include "command_line.h"
#include "intentsim/sim/huge_pages.h"
#include "output.h"

int main(int argc, char** argv) {
  using namespace intentsim::apps;
  InstallInterruptHandler();
  // Recordings come and go in hundreds of megabytes: reuse their memory (docs/benchmarks.md).
  intentsim::sim::RetainFreedMemory();
  const std::unique_ptr<CommandLine> cl = MakeCommandLine();
  if (const std::optional<int> done = ParseCommandLine(*cl, argc, argv, std::cout, std::cerr)) {
    return *done;
  }
  return RunParsed(*cl);
}
