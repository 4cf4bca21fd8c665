#pragma once
// Runs f(i) for i = 0 .. n-1 on `threads` workers (static stride partition: worker w takes
// w, w + workers, ...). Each index writes only its own result slot, so results do not depend on
// the thread count; the first exception (in worker order) is rethrown after all workers join.
#include <algorithm>
#include <exception>
#include <thread>
#include <vector>

namespace lincov {

/// threads <= 0 means all hardware threads.
template <typename F>
void ParallelFor(int n, int threads, F&& f) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int workers = std::max(1, std::min(threads, n));
  if (workers == 1) {
    for (int i = 0; i < n; ++i) f(i);
    return;
  }
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(workers);
  for (int w = 0; w < workers; ++w) {
    pool.emplace_back([&, w] {
      try {
        for (int i = w; i < n; i += workers) f(i);
      } catch (...) {
        errors[w] = std::current_exception();
      }
    });
  }
  for (auto& t : pool) t.join();
  for (auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace lincov
