// The one parallel loop of the code base (the simulator's sweeps, the learning experiments, the
// SOM's batch steps). Items are handed out one at a time, each to one thread, and results are
// written by index, so the outcome never depends on the thread count.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace affordflow {

/// Calls body(i) for every i in [0, n) on up to `threads` threads, the caller's included. Once a
/// call throws no further item starts; the first exception is rethrown after every thread ended.
template <class F>
void parallel_for(size_t n, int threads, const F& body) {
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    for (size_t i; !failed.load() && (i = next.fetch_add(1)) < n;) {
      try {
        body(i);
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        failed.store(true);
      }
    }
  };
  const size_t extra = threads > 1 ? std::min<size_t>(static_cast<size_t>(threads) - 1, n) : 0;
  std::vector<std::thread> pool;
  pool.reserve(extra);
  for (size_t t = 0; t < extra; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

/// Calls f(begin, end) on at most `threads` contiguous slices of [0, count) in parallel; slices
/// start at multiples of `align` (e.g. a SIMD row block). Each index is in exactly one slice.
template <class F>
void parallel_slices(int count, int threads, int align, const F& f) {
  if (count <= 0) return;
  align = std::max(1, align);
  threads = std::max(1, std::min(threads, (count + align - 1) / align));
  if (threads == 1) {
    f(0, count);
    return;
  }
  const int chunk = ((count + threads - 1) / threads + align - 1) / align * align;
  const int slices = (count + chunk - 1) / chunk;
  parallel_for(static_cast<size_t>(slices), threads, [&](size_t s) {
    const int begin = static_cast<int>(s) * chunk;
    f(begin, std::min(count, begin + chunk));
  });
}

}  // namespace affordflow
