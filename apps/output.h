#pragma once
// Output files of the subcommands and interruption. Outputs are written to a temporary name in
// their own folder and renamed into place, so a failure (disk full, an unwritable folder, an
// interrupt) leaves the old file or nothing, never a partial one. An output that already exists
// is refused unless the command was given --force.

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace intentsim::apps {

/// Exit code after SIGINT or SIGTERM (128 + SIGINT, as shells report it).
inline constexpr int kExitInterrupted = 130;

/// Thrown by ThrowIfInterrupted; main prints `intentsim <sub>: interrupted` and exits 130.
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

/// Installs the SIGINT/SIGTERM handler (main, once). Until a command calls AcceptInterrupts the
/// handler restores the default action and re-raises, so commands that never poll still stop.
void InstallInterruptHandler();
/// From now on SIGINT/SIGTERM only set a flag that ThrowIfInterrupted turns into Interrupted.
/// For commands that call ThrowIfInterrupted in their long loops (progress callbacks).
void AcceptInterrupts();
/// Throws Interrupted once SIGINT or SIGTERM has arrived.
void ThrowIfInterrupted();
/// Whether SIGINT or SIGTERM has arrived (after AcceptInterrupts): for work that is told to stop
/// and stops by itself (generate) rather than through an exception.
bool InterruptRequested();

/// Checks, before any work, that `path` (given as `option`, e.g. "--json") may be written:
/// it must not exist unless `force`, must be a regular file when it exists (never a folder, a
/// link, a device, a FIFO or a socket, even with `force`), must not be one of the command's
/// `inputs` (compared by device and inode), and its folder must accept new files
/// (checked by creating and removing a probe file). A folder that does not exist yet is checked
/// at its nearest existing ancestor: it is created with its missing parents, as `mkdir -p`
/// would, when the file is written. Throws std::invalid_argument when the file exists,
/// std::runtime_error naming the folder and the reason otherwise (an ancestor that is a file, no
/// permission, a read-only file system). Then removes the temporaries of `path` that killed runs
/// left (predictor::RemoveStaleTemporaries).
void CheckOutputFile(const std::string& option, const std::string& path, bool force,
                     const std::vector<std::string>& inputs = {});
/// The inputs of a command reading the recordings of folder `data` (every recording file, its
/// scene.xml and manifest.json) and the files `others` (models, scenes), for CheckOutputFile.
std::vector<std::string> CommandInputs(const std::string& data,
                                       const std::vector<std::string>& others = {});
/// The same for an output folder: it may be missing (it is created with its missing parents when
/// the output is written), or, unless `force`, an empty folder; a non-empty folder needs `force`
/// (files of the same name are replaced).
void CheckOutputFolder(const std::string& option, const std::string& dir, bool force);

/// Calls `write(tmp)` with a temporary name in the folder of `path` (created with its missing
/// parents first), then renames it to `path`.
/// On any failure (an exception from `write`, a failed rename) the temporary file is removed and
/// std::runtime_error naming `path` and the reason is thrown (Interrupted passes through).
void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& tmp)>& write);
/// Writes `bytes` to `path` through WriteFileAtomically, checking every write and the close
/// (disk full, file size limit); the error names `path` and the cause, never the temporary.
void WriteBinaryFile(const std::string& path, const std::string& bytes);
/// WriteBinaryFile of a text.
void WriteTextFile(const std::string& path, const std::string& text);
/// Calls `write(tmp_dir)` with a fresh temporary folder beside `dir` (whose missing parents are
/// created first), then moves every file it wrote into `dir` (created when missing; files of the
/// same name replaced). On failure the
/// temporary folder is removed and nothing is moved. Returns the final paths, sorted.
std::vector<std::string> WriteFolderAtomically(
    const std::string& dir, const std::function<void(const std::string& tmp_dir)>& write);

}  // namespace intentsim::apps
