#pragma once
// Files written through a temporary name in their own folder, `<file>.tmp-<pid>-<n>`, and renamed
// into place once complete: a failure, an interrupt or a kill leaves the old file or none, never
// a partial one. A killed process leaves its temporary behind; RemoveOrphanedTemporaries clears
// those of processes that no longer run.

#include <functional>
#include <string>

namespace intentsim::sim {

/// Calls `write(tmp)` with `<path>.tmp-<pid>-<n>` (n counts the calls of the process, so threads
/// writing the same path do not share a temporary), then renames the temporary to `path`. On any
/// failure the temporary is removed and std::runtime_error is thrown; its message names `path`,
/// never the temporary (a message of `write` that names the temporary is rewritten).
void WriteFileAtomically(const std::string& path,
                         const std::function<void(const std::string& tmp)>& write);

/// Writes `text` to `path` through WriteFileAtomically, checking every write and the close.
void WriteTextFileAtomically(const std::string& path, const std::string& text);

/// Removes the files `<name>.tmp-<pid>` and `<name>.tmp-<pid>-<n>` in `dir` whose process no
/// longer runs (a killed run's).
/// Those of running processes stay: another shard may be writing into the same folder. Returns
/// the number removed; a folder that does not exist has none.
int RemoveOrphanedTemporaries(const std::string& dir);

}  // namespace intentsim::sim
