// Writes the benchmark's N pairs as X.csv and Y.csv, so the side-by-side scripts use the same data.
#include <cstdlib>
#include <iostream>
#include <string>

#include "bench_data.hpp"
#include "lspbd/io/io.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: lspbd_bench_data N OUTDIR\n";
    return 2;
  }
  const auto data = lspbd::bench::smooth_curves(std::atol(argv[1]));
  const std::string dir = argv[2];
  lspbd::write_matrix_csv(dir + "/X.csv", {{"x", "y", "z", "dx", "dy", "dz"}, data.X});
  lspbd::write_matrix_csv(dir + "/Y.csv", {{"dx", "dy", "dz", "ddx", "ddy", "ddz"}, data.Y});
  return 0;
}
