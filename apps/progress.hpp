#pragma once
// A progress bar with an estimate of the time left, on stderr when it is a terminal; silent otherwise.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <string>

namespace lspbd::cli {

inline std::function<void(int, int)> progress_bar(std::string label) {
  if (!::isatty(2)) return {};
  const auto start = std::chrono::steady_clock::now();
  return [label = std::move(label), start](int done, int total) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double left = done > 0 ? s * (total - done) / done : 0.0;
    const int width = 30, filled = total ? width * done / total : width;
    std::fprintf(stderr, "\r%s [%.*s%*s] %d/%d, %.0f s left ", label.c_str(), filled, "##############################",
                 width - filled, "", done, total, left);
    if (done == total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  };
}

}  // namespace lspbd::cli
