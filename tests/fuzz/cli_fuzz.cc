// Fuzzes the argument parsing of the `intentsim` command (apps/command_line.h): the input is an
// argument list, one argument per line, parsed by the same CLI11 app the command builds, with
// every subcommand and its options and checks, and nothing run. Parsing must end in one of three
// ways: help or version printed (exit 0), a usage error `intentsim[ <sub>]: <what>; run
// 'intentsim[ <sub>] --help' for usage` (exit 2), or exactly one subcommand to run. Anything else
// (another exception, a crash, a sanitizer report) is a bug. The dictionary holds the
// subcommands and their option names.
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "command_line.h"

namespace {

void Require(bool condition) {
  if (!condition) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<std::string> args{"intentsim"};
  std::string arg;
  for (size_t i = 0; i < size; ++i) {
    const char c = static_cast<char>(data[i]);
    if (c == '\n') {
      args.push_back(arg);
      arg.clear();
    } else if (c != '\0') {  // a C argument cannot hold a NUL
      arg += c;
    }
  }
  if (!arg.empty()) args.push_back(arg);
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());

  const std::unique_ptr<intentsim::apps::CommandLine> cl = intentsim::apps::MakeCommandLine();
  std::ostringstream out, err;
  const std::optional<int> done =
      intentsim::apps::ParseCommandLine(*cl, static_cast<int>(argv.size()), argv.data(), out, err);
  if (done) {
    Require(*done == 0 || *done == intentsim::apps::kExitUsage);
    if (*done == 0) Require(!out.str().empty());
    if (*done == intentsim::apps::kExitUsage) {
      const std::string e = err.str();
      // "...; run 'intentsim <sub> --help' for usage", or an unknown subcommand's
      // "...; hint: intentsim --help".
      Require(e.rfind("intentsim", 0) == 0 &&
              (e.find("--help' for usage\n") != std::string::npos ||
               e.find("hint: intentsim --help\n") != std::string::npos));
    }
    return 0;
  }
  int parsed = 0;
  for (const auto& run : cl->runs) parsed += run.first->parsed() ? 1 : 0;
  Require(parsed == 1);
  return 0;
}
