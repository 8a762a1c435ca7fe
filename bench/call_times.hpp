#pragma once
// Per-call timings of a benchmark loop, reported as p50 and p99 counters (microseconds).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

namespace lspbd::bench {

class CallTimes {
 public:
  using Clock = std::chrono::steady_clock;
  CallTimes() { ns_.reserve(1 << 20); }  // the first million calls; reserved so recording never allocates
  void add(Clock::time_point t0, Clock::time_point t1) {
    if (ns_.size() < ns_.capacity()) ns_.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
  }
  //! p50 and p99 as counters named prefix + "p50_us" and prefix + "p99_us".
  void report(benchmark::State& state, const std::string& prefix = "") {
    std::sort(ns_.begin(), ns_.end());
    auto pct = [&](double q) {
      return ns_.empty() ? 0.0 : ns_[static_cast<size_t>(q * static_cast<double>(ns_.size() - 1))];
    };
    state.counters[prefix + "p50_us"] = pct(0.50) / 1e3;
    state.counters[prefix + "p99_us"] = pct(0.99) / 1e3;
  }

 private:
  std::vector<double> ns_;

 public:
  [[nodiscard]] size_t size() const noexcept { return ns_.size(); }
};

}  // namespace lspbd::bench
