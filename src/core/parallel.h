// Threads of the library's own: a group that starts and joins them, and a parallel loop over
// independent tasks (chunked streams' parts, whose sizes are alike, need nothing smarter).
// No exceptions cross them: the codec reports errors through its tasks' results.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace quadzip::core {

// 0: one thread per core.
inline unsigned thread_count(unsigned asked) {
  if (asked) return asked;
  return std::max(1u, std::thread::hardware_concurrency());
}

// Up to `count` threads running fn(), joined on destruction. Fewer if the system refuses
// them, and none in a WebAssembly build without threads: callers run the same work on the
// calling thread as well, so it gets done either way.
class ThreadGroup {
 public:
  template <class Fn>
  ThreadGroup(size_t count, const Fn& fn) {
#if !(defined(__EMSCRIPTEN__) && !defined(__EMSCRIPTEN_PTHREADS__))
    threads_.reserve(count);
    for (size_t t = 0; t < count; ++t) {
#if defined(__cpp_exceptions)
      try {
        threads_.emplace_back(fn);
      } catch (...) {
        break;
      }
#else
      threads_.emplace_back(fn);
#endif
    }
#else
    (void)count, (void)fn;
#endif
  }
  ~ThreadGroup() {
    for (std::thread& t : threads_) t.join();
  }
  ThreadGroup(const ThreadGroup&) = delete;
  ThreadGroup& operator=(const ThreadGroup&) = delete;

 private:
  std::vector<std::thread> threads_;
};

// fn(i) for every i in [0, n), each exactly once, on the calling thread and up to threads - 1
// more taking indices in order from one counter; returns when all are done.
template <class Fn>
void parallel_for(size_t n, unsigned threads, Fn&& fn) {
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i; (i = next.fetch_add(1, std::memory_order_relaxed)) < n;) fn(i);
  };
  ThreadGroup extra(std::min<size_t>(thread_count(threads), n) - (n > 0), work);
  work();
}

}  // namespace quadzip::core
