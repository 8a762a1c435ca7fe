#pragma once
// The count of a seeded random property test: `fallback` locally, LSPBD_TEST_CASES when set (CI can run millions).
#include <algorithm>
#include <cstdlib>

namespace lspbd::test {

inline int case_count(int fallback) {
  const char* s = std::getenv("LSPBD_TEST_CASES");
  return s ? std::max(1, std::atoi(s)) : fallback;
}

}  // namespace lspbd::test
