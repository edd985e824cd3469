#include "intentsim/predictor/file_rules.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <regex>
#include <stdexcept>
#include <system_error>

namespace intentsim::predictor {
namespace {

namespace fs = std::filesystem;

// What a file of mode `mode` is, for messages ("a FIFO").
std::string FileKind(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISLNK(mode)) return "a symbolic link";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  return "not a regular file";
}

// Whether process `pid` exists (ours counts: another thread may be writing that temporary).
bool TemporaryOwnerRuns(long long pid) {
  if (pid == ::getpid()) return true;
  if (pid <= 0 || pid != static_cast<pid_t>(pid)) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

// `text` with the regular expression's special characters escaped.
std::string RegexQuoted(const std::string& text) {
  static const std::string kSpecial = R"(\^$.|?*+()[]{})";
  std::string out;
  for (char c : text) {
    if (kSpecial.find(c) != std::string::npos) out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

std::uintmax_t CheckInputFile(const std::string& what, const std::string& path,
                              std::uintmax_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int err = errno;
    if (err == ENOENT) {
      throw std::runtime_error(what + " " + path +
                               ": cannot open file (no such file); hint: check the path");
    }
    throw std::runtime_error(what + " " + path + ": cannot read it (" + std::strerror(err) + ")");
  }
  if (!S_ISREG(st.st_mode)) {
    throw std::runtime_error(what + " " + path + ": is " + FileKind(st.st_mode) +
                             ", expected a regular file; hint: only regular files are read " +
                             "(copy the data into a file first)");
  }
  const auto size = static_cast<std::uintmax_t>(st.st_size);
  if (size > max_bytes) {
    throw std::runtime_error(what + " " + path + ": " + std::to_string(size) +
                             " bytes, more than the limit of " + std::to_string(max_bytes) +
                             " bytes for this kind of file; hint: is it the right file?");
  }
  return size;
}

std::string ReadTextFile(const std::string& what, const std::string& path,
                         std::uintmax_t max_bytes) {
  CheckInputFile(what, path, max_bytes);
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    throw std::runtime_error(what + " " + path + ": cannot open file (" + std::strerror(errno) +
                             ")");
  }
  std::string text;
  struct stat st {};
  std::string problem;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    problem = "is no longer a regular file";
  } else if (static_cast<std::uintmax_t>(st.st_size) > max_bytes) {
    problem = "grew beyond the limit of " + std::to_string(max_bytes) + " bytes";
  } else {
    char buf[1 << 16];
    for (;;) {
      const ssize_t n = ::read(fd, buf, sizeof(buf));
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        problem = std::string("read error (") + std::strerror(errno) + ")";
        break;
      }
      if (n == 0) break;
      text.append(buf, static_cast<size_t>(n));
      if (text.size() > max_bytes) {
        problem = "grew beyond the limit of " + std::to_string(max_bytes) + " bytes";
        break;
      }
    }
  }
  ::close(fd);
  if (!problem.empty()) throw std::runtime_error(what + " " + path + ": " + problem);
  return text;
}

void RefuseIrregularOutput(const std::string& what, const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return;
  std::string hint = "hint: name a regular file (or a new one)";
  if (S_ISLNK(st.st_mode)) hint = "hint: name the link's target itself";
  if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) {
    hint = "hint: write to a regular file and copy it from there";
  }
  throw std::invalid_argument(what + " " + path + ": is " + FileKind(st.st_mode) +
                              "; only regular files are written or replaced, even with --force; " +
                              hint);
}

void RefuseOutputThatIsAnInput(const std::string& what, const std::string& output,
                               const std::vector<std::string>& inputs) {
  struct stat out {};
  if (::stat(output.c_str(), &out) != 0) return;  // a new file cannot be an input
  for (const std::string& input : inputs) {
    struct stat in {};
    if (::stat(input.c_str(), &in) != 0) continue;
    if (in.st_dev == out.st_dev && in.st_ino == out.st_ino) {
      throw std::invalid_argument(what + " " + output + ": is an input of this command (" + input +
                                  "); it is never overwritten, even with --force; hint: name " +
                                  "another output file");
    }
  }
}

std::vector<std::string> RecordingFolderInputs(const std::string& dir) {
  static const std::regex kInput(
      R"(p\d+_\d+_(human_data|gaze_data|object_data|segmentations)\.hdf5|scene\.xml|manifest\.json)");
  std::vector<std::string> out;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    if (std::regex_match(e.path().filename().string(), kInput)) out.push_back(e.path().string());
  }
  return out;
}

std::string TemporaryName(const std::string& path, long long pid,
                          std::optional<unsigned long long> n) {
  std::string out = path + ".tmp-" + std::to_string(pid);
  if (n) out += "-" + std::to_string(*n);
  return out;
}

int RemoveStaleTemporaries(const std::string& dir, const std::string& base) {
  const std::regex temporary((base.empty() ? std::string(".+") : RegexQuoted(base)) +
                             R"(\.tmp-(\d{1,18})(-\d{1,20})?(\.tmp(-\d{1,18}(-\d{1,20})?)?)?)");
  std::error_code ec;
  int removed = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (!std::regex_match(name, m, temporary) || TemporaryOwnerRuns(std::stoll(m[1].str()))) {
      continue;
    }
    std::error_code remove_ec;
    const fs::file_status status = e.symlink_status(remove_ec);
    if (!fs::is_regular_file(status) && !fs::is_directory(status)) continue;
    if (fs::remove_all(e.path(), remove_ec) > 0) ++removed;
  }
  return removed;
}

}  // namespace intentsim::predictor
