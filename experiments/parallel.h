// SPDX-License-Identifier: BSD-3-Clause
// Runs independent cases on a few threads. Each case must touch only its own data (its own World,
// its own results slot); the outcome is then identical to a serial run, bit for bit.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace phd::exp {

// Number of worker threads for `requested` (0: one per hardware thread), never more than `tasks`.
inline int worker_count(int requested, size_t tasks) {
  const int hw = std::max(1u, std::thread::hardware_concurrency());
  return static_cast<int>(std::min<size_t>(tasks, static_cast<size_t>(requested > 0 ? requested : hw)));
}

// Calls fn(i) for every i in indices, on up to `jobs` threads. After a failure no new call starts (the
// running ones finish); the exception of the failed call earliest in `indices` is rethrown, so which
// error is reported does not depend on `jobs`: every call before a failed one had started, and ran.
template <class Fn>
void parallel_for(const std::vector<size_t>& indices, int jobs, Fn&& fn) {
  const int n = worker_count(jobs, indices.size());
  if (n <= 1) {
    for (size_t i : indices) fn(i);
    return;
  }
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  size_t error_k = indices.size();  // position in indices of the reported error
  std::mutex error_mutex;
  auto worker = [&] {
    for (size_t k; !failed && (k = next.fetch_add(1)) < indices.size();) {
      try {
        fn(indices[k]);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (k < error_k) {
          error = std::current_exception();
          error_k = k;
        }
        failed = true;
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < n; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace phd::exp
