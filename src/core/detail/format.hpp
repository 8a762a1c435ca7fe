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

}  // namespace lspbd::detail
