#include "atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <regex>
#include <stdexcept>
#include <system_error>

namespace intentsim::sim {
namespace {

namespace fs = std::filesystem;

// `text` with every occurrence of `from` replaced by `to`.
std::string ReplaceAll(std::string text, const std::string& from, const std::string& to) {
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

// Whether process `pid` exists (ours counts: another thread may be writing that temporary).
bool ProcessRuns(long long pid) {
  if (pid == ::getpid()) return true;
  if (pid <= 0 || pid != static_cast<pid_t>(pid)) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

}  // namespace

void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& tmp)>& write) {
  // Unique per call: threads of one process may write the same file (every recording of a
  // folder writes its scene.xml).
  static std::atomic<unsigned long long> next{0};
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid()) + "-" +
                          std::to_string(next.fetch_add(1, std::memory_order_relaxed));
  std::error_code ec;
  try {
    write(tmp);
  } catch (const std::exception& e) {
    fs::remove(tmp, ec);
    throw std::runtime_error(ReplaceAll(e.what(), tmp, path));
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot move the finished file into place (" + ec.message() +
                             ")");
  }
}

void WriteTextFileAtomically(const std::string& path, const std::string& text) {
  WriteFileAtomically(path, [&](const std::string& tmp) {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw std::runtime_error(tmp + ": cannot create the file: " + std::strerror(errno));
    const bool wrote =
        std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0;
    const int write_errno = errno;
    if (std::fclose(f) != 0 || !wrote) {
      throw std::runtime_error(tmp +
                               ": write failed: " + std::strerror(wrote ? errno : write_errno) +
                               " (disk full or over the file size limit?)");
    }
  });
}

int RemoveOrphanedTemporaries(const std::string& dir) {
  static const std::regex kTemporary(R"(.+\.tmp-(\d{1,18})(-\d{1,20})?)");
  std::error_code ec;
  int removed = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (!std::regex_match(name, m, kTemporary) || ProcessRuns(std::stoll(m[1].str()))) continue;
    std::error_code remove_ec;
    if (fs::is_regular_file(e.path(), remove_ec) && fs::remove(e.path(), remove_ec)) ++removed;
  }
  return removed;
}

}  // namespace intentsim::sim
