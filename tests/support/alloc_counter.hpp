#pragma once
// Counts heap allocations made by the current thread between start() and stop(), by interposing
// malloc/calloc/realloc (glibc). Used to prove the real-time paths allocate nothing.
#include <cstddef>

namespace lspbd::test {

//! True when the interposer is active in this build (not under sanitizers, which own malloc).
bool alloc_counting_available() noexcept;

class AllocCounter {
 public:
  AllocCounter() noexcept;
  ~AllocCounter();
  AllocCounter(const AllocCounter&) = delete;
  AllocCounter& operator=(const AllocCounter&) = delete;
  //! Allocations seen since construction.
  [[nodiscard]] std::size_t count() const noexcept;

 private:
  std::size_t start_;
};

}  // namespace lspbd::test
