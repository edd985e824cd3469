#pragma once
// The rules every file the project reads or writes goes through (docs/reliability.md, "Rules"):
// inputs are regular files of a stated size, outputs replace regular files only and never one of
// the command's own inputs, and temporaries carry a name a later run can recognise and clear.
// They live here, in the library every other one links, so that the command, the recording
// reader and writer and the model reader share one implementation.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace intentsim::predictor {

/// Largest scene, episode, human model or scene.xml file read (64 MiB; the MoGaze room is 20 kB).
inline constexpr std::uintmax_t kMaxTextInputBytes = 64ull << 20;
/// Largest model file read (1 GiB; a 1,000-unit LSTM is about 40 MB).
inline constexpr std::uintmax_t kMaxModelBytes = 1ull << 30;
/// Largest recording file read (64 GiB; a MoGaze-sized synthetic human_data is about 300 MB).
inline constexpr std::uintmax_t kMaxRecordingFileBytes = 64ull << 30;

/// Checks, before anything opens it, that `path` is a regular file (links followed) of at most
/// `max_bytes`; returns its size. A FIFO, device, socket or folder is refused, so that no read
/// can block on a FIFO or stream from /dev/zero. `what` names the input in the message
/// ("model", "scene file", "--scene"). Throws std::runtime_error: `<what> <path>: <problem>;
/// hint: …` (missing, not a regular file, too large).
std::uintmax_t CheckInputFile(const std::string& what, const std::string& path,
                              std::uintmax_t max_bytes);

/// The text of the regular file `path` of at most `max_bytes` (CheckInputFile), opened without
/// blocking (O_NONBLOCK, and checked again after the open: a FIFO put in its place meanwhile is
/// refused, not waited on). Throws std::runtime_error naming `what` and `path`.
std::string ReadTextFile(const std::string& what, const std::string& path,
                         std::uintmax_t max_bytes = kMaxTextInputBytes);

/// Throws std::invalid_argument when `path` exists and is not a regular file: a symbolic link
/// (which a rename would replace, not its target), a folder, a device (/dev/full, /dev/stdout), a
/// FIFO or a socket. Such targets are refused whatever --force says. `what` names the output
/// ("--json"). An absent path passes.
void RefuseIrregularOutput(const std::string& what, const std::string& path);

/// Throws std::invalid_argument when `output` is the same file as one of `inputs` (same device
/// and inode, links followed; an input that does not exist is ignored).
void RefuseOutputThatIsAnInput(const std::string& what, const std::string& output,
                               const std::vector<std::string>& inputs);

/// The files of a folder of recordings that commands read: `pP_S_<stream>.hdf5`, `scene.xml` and
/// `manifest.json` directly in `dir` (none when `dir` is not a folder).
std::vector<std::string> RecordingFolderInputs(const std::string& dir);

/// The temporary name for `path` written by process `pid`: `<path>.tmp-<pid>`, plus `-<n>` when
/// `n` is given (several temporaries of one process).
std::string TemporaryName(const std::string& path, long long pid,
                          std::optional<unsigned long long> n = std::nullopt);

/// Removes the temporaries in `dir` whose process no longer runs: entries named
/// `<base>.tmp-<pid>` with an optional `-<n>`, `.tmp` or `.tmp-<pid>[-<n>]` after it (a
/// temporary of a temporary), files or folders. With `base` empty, those of any name; else only
/// those of the output `base` (a file name in `dir`). Temporaries of running processes stay (a
/// shard or another command may be writing them). Returns the number removed.
int RemoveStaleTemporaries(const std::string& dir, const std::string& base = "");

}  // namespace intentsim::predictor
