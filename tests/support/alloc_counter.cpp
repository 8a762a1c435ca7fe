#include "alloc_counter.hpp"

#include <cstdlib>

#if defined(__SANITIZE_ADDRESS__)
#define LSPBD_NO_MALLOC_HOOK 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || __has_feature(thread_sanitizer)
#define LSPBD_NO_MALLOC_HOOK 1
#endif
#endif

namespace {
thread_local std::size_t g_allocations = 0;
thread_local int g_active = 0;
}  // namespace

#ifndef LSPBD_NO_MALLOC_HOOK
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);

void* malloc(std::size_t n) {
  if (g_active) ++g_allocations;
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  if (g_active) ++g_allocations;
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  if (g_active) ++g_allocations;
  return __libc_realloc(p, n);
}
}
#endif

namespace lspbd::test {

bool alloc_counting_available() noexcept {
#ifdef LSPBD_NO_MALLOC_HOOK
  return false;
#else
  return true;
#endif
}

AllocCounter::AllocCounter() noexcept : start_(g_allocations) { ++g_active; }
AllocCounter::~AllocCounter() { --g_active; }
std::size_t AllocCounter::count() const noexcept { return g_allocations - start_; }

}  // namespace lspbd::test
