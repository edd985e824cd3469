#pragma once
// Starting a thread with an error that says why it could not start.

#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <utility>

namespace intentsim::predictor {

/// Starts `f(args...)` on a new thread. When the system refuses one (std::thread's
/// std::system_error, "Resource temporarily unavailable" alone), throws std::runtime_error
/// naming `what`, the cause and a hint instead.
template <typename F, typename... Args>
std::thread StartThread(const std::string& what, F&& f, Args&&... args) {
  try {
    return std::thread(std::forward<F>(f), std::forward<Args>(args)...);
  } catch (const std::system_error& e) {
    throw std::runtime_error(
        "cannot start " + what + " (" + e.code().message() +
        "): the process's limit on threads, stack or virtual memory is reached; hint: use fewer "
        "--threads, or raise `ulimit -u`, `ulimit -v`, or lower `ulimit -s` (each thread's stack)");
  }
}

}  // namespace intentsim::predictor
