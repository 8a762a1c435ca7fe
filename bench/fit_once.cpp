// One exact LS-SVM fit on the benchmark data, timed (best of R) with the fit's peak memory, for the
// side-by-side run against scikit-learn (bench/sklearn_kernel_ridge.py), which measures itself the same way:
// peak resident memory (VmHWM) minus the resident memory just before the first fit (VmRSS).
// Usage: lspbd_bench_fit N [REPEATS]; prints {"n":..,"seconds":..,"peak_extra_mb":..}.
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

#include "bench_data.hpp"
#include "lspbd/learn/lssvm.hpp"

namespace {
double status_mb(const std::string& key) {  // a /proc/self/status field, in MB
  std::ifstream in("/proc/self/status");
  std::string k;
  double kb = 0;
  while (in >> k) {
    if (k == key + ":") {
      in >> kb;
      return kb / 1024.0;
    }
    in.ignore(1 << 20, '\n');
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: lspbd_bench_fit N [REPEATS]\n";
    return 2;
  }
  const long n = std::atol(argv[1]);
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
  const auto data = lspbd::bench::smooth_curves(n);
  const double rss_before = status_mb("VmRSS");
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const lspbd::Lssvm m = lspbd::Lssvm::fit(data.X, data.Y, {300.0, 16.0});
    const auto t1 = std::chrono::steady_clock::now();
    if (m.size() != n) return 1;
    best = std::min(best, std::chrono::duration<double>(t1 - t0).count());
  }
  std::cout << "{\"n\": " << n << ", \"seconds\": " << best
            << ", \"peak_extra_mb\": " << status_mb("VmHWM") - rss_before << "}\n";
  return 0;
}
