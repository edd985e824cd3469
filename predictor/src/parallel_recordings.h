#pragma once
// Work on the recordings of a split, several at a time: the one thread pool of Evaluate and
// TrainModel. Results must not depend on the thread count, so callers keep one result per
// recording (or only order-independent sums) and merge them in recording order.

#include <functional>

namespace intentsim::predictor::internal {

/// Runs `work(k)` for every k in [0, count) on `threads` worker threads (at most `count`), each
/// thread taking the next k when it is done with its last: at most `threads` calls run at once.
/// `progress(done)` runs on the calling thread after recordings finish (possibly several per
/// call), last with done == count. When `work` throws, no new k starts and, once the running calls
/// have returned, the exception of the lowest k is rethrown; when `progress` throws, the same
/// happens with its exception. Throws std::invalid_argument when threads < 1.
void ForEachRecording(int count, int threads, const std::function<void(int k)>& work,
                      const std::function<void(int done)>& progress);

}  // namespace intentsim::predictor::internal
