#include "parallel_recordings.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "intentsim/predictor/start_thread.h"

namespace intentsim::predictor::internal {

void ForEachRecording(int count, int threads, const std::function<void(int k)>& work,
                      const std::function<void(int done)>& progress) {
  if (threads < 1) {
    throw std::invalid_argument("threads = " + std::to_string(threads) +
                                "; violated constraint: >= 1");
  }
  if (count <= 0) return;
  std::mutex mutex;
  std::condition_variable changed;
  int next = 0, done = 0, running = 0;
  bool stop = false;
  int failed_at = count;  // lowest k whose work threw
  std::exception_ptr failure;

  auto worker = [&] {
    std::unique_lock lock(mutex);
    while (!stop && next < count) {
      const int k = next++;
      ++running;
      lock.unlock();
      std::exception_ptr error;
      try {
        work(k);
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      --running;
      ++done;
      if (error) {
        stop = true;
        if (k < failed_at) {
          failed_at = k;
          failure = error;
        }
      }
      changed.notify_all();
    }
  };
  const int n = std::min(threads, count);
  std::vector<std::thread> pool;
  pool.reserve(n);
  try {
    for (int t = 0; t < n; ++t) {
      pool.push_back(StartThread(std::to_string(n) + " recording threads (--threads)", worker));
    }
  } catch (...) {
    // The workers that did start finish their recording and end; none is left joinable (a
    // second thread that could not start ended the process in std::terminate).
    {
      std::lock_guard lock(mutex);
      stop = true;
    }
    changed.notify_all();
    for (std::thread& t : pool) t.join();
    throw;
  }

  // Progress on the calling thread: callbacks (Python's, the command's interrupt check) need not
  // be thread-safe, and an exception thrown there stops the run like a failed recording.
  std::exception_ptr progress_failure;
  {
    std::unique_lock lock(mutex);
    int reported = 0;
    while (true) {
      changed.wait(lock,
                   [&] { return done != reported || ((stop || next >= count) && running == 0); });
      const bool finished = (stop || next >= count) && running == 0;
      if (done != reported && !stop && progress) {
        reported = done;
        lock.unlock();
        try {
          progress(reported);
        } catch (...) {
          progress_failure = std::current_exception();
        }
        lock.lock();
        if (progress_failure) stop = true;
        continue;
      }
      reported = done;
      if (finished) break;
    }
  }
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  if (progress_failure) std::rethrow_exception(progress_failure);
}

}  // namespace intentsim::predictor::internal
