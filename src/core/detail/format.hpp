#pragma once
// Message building for errors (g++ 12 has no <format>).
#include <sstream>
#include <string>

namespace lspbd::detail {

template <class... Args>
std::string cat(const Args&... args) {
  std::ostringstream os;
  os.precision(10);
  (os << ... << args);
  return os.str();
}

//! v with 4 significant digits, for the lines a user reads (cat keeps 10, for messages that must be exact).
inline std::string short_number(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

}  // namespace lspbd::detail
