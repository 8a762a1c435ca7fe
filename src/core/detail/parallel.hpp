#pragma once
// Runs job(i) for i in [0, count) on up to `threads` threads (0 = every core). Jobs write to their own
// slots, so results do not depend on the thread count. The first exception a job throws is rethrown
// here after every thread has stopped taking jobs.
#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace lspbd::detail {

// True on a thread while it runs parallel_for's jobs (with any thread count, so what a job does never
// depends on the count): code that could start threads of its own (the BLAS) stays on one core there.
inline thread_local bool t_in_parallel_for = false;
[[nodiscard]] inline bool in_parallel_for() noexcept { return t_in_parallel_for; }

template <class Job>
void parallel_for(int count, int threads, Job&& job) {
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    const bool outer = t_in_parallel_for;
    t_in_parallel_for = true;
    for (int i = next++; i < count && !failed; i = next++) {
      try {
        job(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
    t_in_parallel_for = outer;
  };
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int n = std::max(1, std::min(count, threads > 0 ? threads : hw));
  std::vector<std::thread> pool;
  for (int i = 1; i < n; ++i) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace lspbd::detail
