#pragma once
// Runs the `intentsim` command as a user would, for tests of the command line.

#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace intentsim::test {

struct CommandResult {
  int exit_code = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

/// Runs `command` through the shell; captures stdout and stderr.
inline CommandResult RunCommand(const std::string& command) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(INTENTSIM_TEST_TMPDIR) / "app_runs";
  fs::create_directories(dir);
  static int counter = 0;
  const fs::path err_file =
      dir / ("stderr-" + std::to_string(::getpid()) + "-" + std::to_string(++counter) + ".txt");
  const std::string cmd = command + " 2>" + err_file.string();
  CommandResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  FILE* e = fopen(err_file.c_str(), "r");
  if (e) {
    while ((n = fread(buf.data(), 1, buf.size(), e)) > 0) r.err.append(buf.data(), n);
    fclose(e);
  }
  return r;
}

/// Runs `intentsim <args>` through the shell; captures stdout and stderr. `prefix` comes first
/// in the shell's command line (`ulimit -v 250000 && exec timeout 60`, say).
inline CommandResult RunIntentsim(const std::string& args, const std::string& prefix = "") {
  return RunCommand(prefix + (prefix.empty() ? "" : " ") + std::string(INTENTSIM_BINARY) + " " +
                    args);
}

/// The bytes of the file at `path` (empty when it cannot be read): what a command wrote.
inline std::string ReadFileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace intentsim::test
