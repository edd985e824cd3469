#include "atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <new>
#include <stdexcept>
#include <system_error>

#include "intentsim/predictor/file_rules.h"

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

}  // namespace

void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& tmp)>& write) {
  // Unique per call: threads of one process may write the same file (every recording of a
  // folder writes its scene.xml).
  static std::atomic<unsigned long long> next{0};
  const std::string tmp =
      predictor::TemporaryName(path, ::getpid(), next.fetch_add(1, std::memory_order_relaxed));
  // A link, device or FIFO under the final name is never replaced (docs/reliability.md, Rules).
  predictor::RefuseIrregularOutput("output", path);
  std::error_code ec;
  try {
    write(tmp);
  } catch (const std::bad_alloc&) {
    fs::remove(tmp, ec);
    throw;  // out of memory stays out of memory (the commands' report and hint)
  } catch (const std::exception& e) {
    fs::remove(tmp, ec);
    throw std::runtime_error(ReplaceAll(e.what(), tmp, path));
  }
  try {
    predictor::RefuseIrregularOutput("output", path);  // it may have appeared meanwhile
  } catch (const std::exception&) {
    fs::remove(tmp, ec);
    throw;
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
      const int err = wrote ? errno : write_errno;
      throw std::runtime_error(tmp + ": write failed: " + std::strerror(err) +
                               (err == ENOMEM
                                    ? " (out of memory; hint: free memory or raise ulimit -v)"
                                    : " (disk full or over the file size limit?)"));
    }
  });
}

int RemoveOrphanedTemporaries(const std::string& dir) {
  return predictor::RemoveStaleTemporaries(dir);
}

}  // namespace intentsim::sim
