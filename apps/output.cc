#include "output.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <new>
#include <system_error>

#include "intentsim/predictor/file_rules.h"

namespace intentsim::apps {
namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_accept_interrupts{false};
std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void OnInterrupt(int sig) {
  // Commands that do not poll, and a second Ctrl-C, get the default action (terminate).
  if (!g_accept_interrupts.load() || g_interrupted.load()) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_interrupted.store(true);
}

std::string Pid() { return std::to_string(::getpid()); }

// The folder a path lies in ("." for a bare file name).
fs::path FolderOf(const fs::path& path) {
  const fs::path parent = path.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

// "dir/" and "dir" name the same folder; filename() of the former is empty.
fs::path WithoutTrailingSlash(const std::string& path) {
  fs::path p(path);
  while (!p.has_filename() && p.has_parent_path() && p != p.root_path()) p = p.parent_path();
  return p;
}

// Why files cannot be created in `folder`, or "" when they can. A folder that does not exist
// yet is judged by its nearest existing ancestor, where its missing parts will be created (as
// `mkdir -p` would) when the output is written. A probe file is created and removed: permission
// bits alone do not tell, e.g. for root or a read-only mount.
std::string FolderProblem(const fs::path& folder) {
  std::error_code ec;
  fs::path existing = folder;
  while (!fs::exists(fs::status(existing, ec))) {
    // A link whose target is missing cannot be made a folder: say so now, not after the work.
    if (fs::is_symlink(fs::symlink_status(existing, ec))) {
      return existing.string() + " is a link to " + fs::read_symlink(existing, ec).string() +
             ", which does not exist";
    }
    const fs::path up = FolderOf(existing);
    if (up == existing) break;  // "/" or "."
    existing = up;
  }
  if (!fs::is_directory(existing, ec)) {
    return existing == folder ? folder.string() + " is not a folder"
                              : existing.string() + " is a file, not a folder";
  }
  const fs::path probe = existing / (".intentsim-write-probe-" + Pid());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) {
    return "cannot create files in folder " + existing.string() + ": " + std::strerror(errno);
  }
  ::close(fd);
  ::unlink(probe.c_str());
  return "";
}

// Creates `folder` and its missing parents (as `mkdir -p`); throws naming `output` otherwise.
void CreateMissingFolders(const fs::path& folder, const std::string& output) {
  std::error_code ec;
  if (fs::is_directory(folder, ec)) return;
  fs::create_directories(folder, ec);
  if (ec) {
    throw std::runtime_error("cannot write " + output + ": creating folder " + folder.string() +
                             " failed (" + ec.message() + "); nothing written");
  }
}

void RemoveQuietly(const fs::path& path) {
  std::error_code ec;
  fs::remove_all(path, ec);
}

}  // namespace

void InstallInterruptHandler() {
  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

void AcceptInterrupts() { g_accept_interrupts.store(true); }

void ThrowIfInterrupted() {
  if (InterruptRequested()) throw Interrupted();
}

bool InterruptRequested() { return g_interrupted.load(); }

void CheckOutputFile(const std::string& option, const std::string& path, bool force,
                     const std::vector<std::string>& inputs) {
  if (path.empty()) throw std::invalid_argument(option + ": empty file name");
  const fs::path p(path);
  std::error_code ec;
  if (fs::is_directory(fs::symlink_status(p, ec))) {
    throw std::invalid_argument(option + " " + path +
                                ": is a folder, expected a file name; hint: name a file in it");
  }
  predictor::RefuseIrregularOutput(option, path);
  predictor::RefuseOutputThatIsAnInput(option, path, inputs);
  if (fs::exists(p, ec) && !force) {
    throw std::invalid_argument(option + " " + path +
                                ": the file already exists; hint: add --force to overwrite it");
  }
  const std::string problem = FolderProblem(FolderOf(p));
  if (!problem.empty()) {
    throw std::runtime_error(option + " " + path + ": " + problem +
                             "; hint: choose a folder you can write to");
  }
  // Temporaries of this output that a killed run of a command left.
  predictor::RemoveStaleTemporaries(FolderOf(p).string(), p.filename().string());
}

std::vector<std::string> CommandInputs(const std::string& data,
                                       const std::vector<std::string>& others) {
  std::vector<std::string> inputs = predictor::RecordingFolderInputs(data);
  inputs.insert(inputs.end(), others.begin(), others.end());
  return inputs;
}

void CheckOutputFolder(const std::string& option, const std::string& dir, bool force) {
  if (dir.empty()) throw std::invalid_argument(option + ": empty folder name");
  const fs::path p = WithoutTrailingSlash(dir);
  std::error_code ec;
  if (fs::exists(p, ec) && !fs::is_directory(p, ec)) {
    throw std::invalid_argument(option + " " + dir + ": is a file, expected a folder");
  }
  if (fs::is_directory(p, ec) && !fs::is_empty(p, ec) && !force) {
    throw std::invalid_argument(option + " " + dir +
                                ": the folder already exists and is not empty; hint: add --force "
                                "to replace the files of the same name in it");
  }
  // The files are written into a temporary folder beside `dir`, then moved into it.
  std::string problem = FolderProblem(FolderOf(p));
  if (problem.empty() && fs::is_directory(p, ec)) problem = FolderProblem(p);
  if (!problem.empty()) {
    throw std::runtime_error(option + " " + dir + ": " + problem +
                             "; hint: choose a folder you can write to");
  }
  predictor::RemoveStaleTemporaries(FolderOf(p).string(), p.filename().string());
}

void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& tmp)>& write) {
  const std::string tmp = predictor::TemporaryName(path, ::getpid());
  CreateMissingFolders(FolderOf(path), path);
  try {
    write(tmp);
  } catch (const Interrupted&) {
    RemoveQuietly(tmp);
    throw;
  } catch (const std::bad_alloc&) {
    RemoveQuietly(tmp);
    throw;  // the command reports out of memory (RunParsed) with its hint
  } catch (const std::exception& e) {
    RemoveQuietly(tmp);
    throw std::runtime_error("cannot write " + path + ": " + e.what() + " (nothing written)");
  }
  try {
    predictor::RefuseIrregularOutput("output", path);  // it may have appeared meanwhile
  } catch (const std::exception&) {
    RemoveQuietly(tmp);
    throw;
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    RemoveQuietly(tmp);
    throw std::runtime_error("cannot write " + path + ": renaming " + tmp + " failed (" +
                             ec.message() + "); nothing written");
  }
}

void WriteTextFile(const std::string& path, const std::string& text) {
  WriteBinaryFile(path, text);
}

void WriteBinaryFile(const std::string& path, const std::string& text) {
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw std::runtime_error(std::string("cannot create it: ") + std::strerror(errno));
    const bool wrote =
        std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0;
    const int write_errno = errno;
    const bool closed = std::fclose(f) == 0;
    if (!wrote || !closed) {
      throw std::runtime_error(std::string("write failed: ") +
                               std::strerror(wrote ? errno : write_errno) +
                               " (disk full or over the file size limit?)");
    }
  });
}

std::vector<std::string> WriteFolderAtomically(
    const std::string& dir, const std::function<void(const std::string& tmp_dir)>& write) {
  const fs::path target = WithoutTrailingSlash(dir);
  const fs::path tmp =
      predictor::TemporaryName((FolderOf(target) / target.filename()).string(), ::getpid());
  RemoveQuietly(tmp);
  CreateMissingFolders(FolderOf(target), dir);
  std::error_code ec;
  fs::create_directory(tmp, ec);
  if (ec) {
    throw std::runtime_error("cannot write into " + dir + ": creating " + tmp.string() +
                             " failed (" + ec.message() + ")");
  }
  try {
    write(tmp.string());
  } catch (const Interrupted&) {
    RemoveQuietly(tmp);
    throw;
  } catch (const std::bad_alloc&) {
    RemoveQuietly(tmp);
    throw;  // the command reports out of memory (RunParsed) with its hint
  } catch (const std::exception& e) {
    RemoveQuietly(tmp);
    throw std::runtime_error("cannot write into " + dir + ": " + e.what() + " (nothing written)");
  }
  // Files of the same name are replaced only when they are regular files (no link, no device).
  try {
    for (const fs::directory_entry& e : fs::directory_iterator(tmp, ec)) {
      predictor::RefuseIrregularOutput("output", (target / e.path().filename()).string());
    }
  } catch (const std::exception& e) {
    RemoveQuietly(tmp);
    throw std::runtime_error("cannot write into " + dir + ": " + e.what() + " (nothing written)");
  }
  // Renames within one file system need no space, so this step does not fail on a full disk.
  std::vector<std::string> written;
  fs::create_directories(target, ec);
  if (!ec) {
    for (const fs::directory_entry& e : fs::directory_iterator(tmp, ec)) {
      const fs::path to = target / e.path().filename();
      fs::rename(e.path(), to, ec);
      if (ec) break;
      written.push_back(to.string());
    }
  }
  RemoveQuietly(tmp);
  if (ec) {
    throw std::runtime_error("cannot write into " + dir + ": moving the files from " +
                             tmp.string() + " failed (" + ec.message() + ")");
  }
  std::sort(written.begin(), written.end());
  return written;
}

}  // namespace intentsim::apps
