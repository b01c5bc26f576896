#pragma once

// One parallel loop for the whole project (graph generation, verification). Tasks are handed
// out dynamically, so results must never depend on which worker ran a task: every task seeds
// its own generator from its identity, and callers merge results in a fixed order.
//
// The loop runs on TBB. Under ThreadSanitizer it runs on std::thread instead: Debian's TBB is
// not instrumented, so ThreadSanitizer cannot see its synchronization and reports races inside
// its scheduler; with std::thread every hand-over between threads is visible, and what is
// checked is exactly the project's own sharing of data between tasks.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#if defined(__SANITIZE_THREAD__)
#define CFVERIFY_PARALLEL_STD_THREAD 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define CFVERIFY_PARALLEL_STD_THREAD 1
#endif
#endif
#ifndef CFVERIFY_PARALLEL_STD_THREAD
#define CFVERIFY_PARALLEL_STD_THREAD 0
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#endif

namespace cfverify {

// The number of workers for a `threads` setting: itself if > 0, else every core.
inline int ResolveThreads(int threads) {
  if (threads > 0) return threads;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// Calls body(i, worker) for every i in [0, n) on ResolveThreads(threads) workers; `worker`, in
// [0, ResolveThreads(threads)), names the worker that runs the task, for per-worker
// workspaces (no two tasks run on one worker at the same time). With one worker the tasks run
// in order on the calling thread. The first exception a task throws is rethrown here once
// every worker has stopped.
template <typename Body>
void ParallelFor(int threads, std::size_t n, Body&& body) {
  const int workers = ResolveThreads(threads);
  if (n == 0) return;
  if (workers <= 1 || n == 1) {
    for (std::size_t i = 0; i < n; ++i) body(i, 0);
    return;
  }
#if CFVERIFY_PARALLEL_STD_THREAD
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&](int worker) {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        body(i, worker);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = n;  // stop handing out tasks
      }
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work, w);
  work(0);
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
#else
  tbb::task_arena arena(workers);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        const int worker = tbb::this_task_arena::current_thread_index();
                        for (std::size_t i = r.begin(); i != r.end(); ++i) body(i, worker);
                      });
  });
#endif
}

}  // namespace cfverify
