#pragma once
// Transparent huge pages for a large buffer not yet touched (Linux madvise(MADV_HUGEPAGE); machines set to
// `madvise`, as Debian's default, give them only on request). An N x N kernel matrix of 7,000 pairs is
// 390 MB, i.e. 96,000 first-touch page faults of 4 KiB, which cost about a third of the fill's time in a
// VM; with 2 MiB pages there are 190. A hint: where it is refused nothing changes.
#include <cstddef>
#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace lspbd::detail {

inline void advise_huge_pages(void* data, std::size_t bytes) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  if (bytes < 4 * kHuge) return;
  // The whole 2 MiB pages inside the buffer (madvise needs a page-aligned start).
  const auto begin = (reinterpret_cast<std::uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) (void)::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data, (void)bytes;
#endif
}

}  // namespace lspbd::detail
