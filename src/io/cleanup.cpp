#include "lspbd/io/cleanup.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include "io/detail/cleanup.hpp"

namespace lspbd {
namespace {

// Fixed slots of malloc'ed absolute paths: the handler only loads pointers, so registering never allocates
// in it and no lock is needed. A full table leaves a path unregistered (it is still removed on errors).
constexpr int kSlots = 1024;
static_assert(std::atomic<char*>::is_always_lock_free, "the signal handler reads the slots");
std::atomic<char*> g_files[kSlots];
std::atomic<char*> g_dirs[kSlots];

void put(std::atomic<char*>* slots, const char* path) {
  char* copy = ::strdup(path);
  if (!copy) return;
  for (int i = 0; i < kSlots; ++i) {
    char* expected = nullptr;
    if (slots[i].compare_exchange_strong(expected, copy)) return;
  }
  std::free(copy);
}

void take(std::atomic<char*>* slots, const char* path) {
  for (int i = 0; i < kSlots; ++i) {
    char* s = slots[i].load();
    if (s && std::strcmp(s, path) == 0 && slots[i].compare_exchange_strong(s, nullptr)) {
      std::free(s);
      return;
    }
  }
}

// A signal blocked in one thread is delivered to another: the handler may run while a worker is between making a
// temporary file and registering it. So every such step counts itself in g_steps, and the handler first says
// the process is ending (g_ending; a step that sees it waits for the end instead), then waits for the steps
// under way to finish (each is a few system calls) before it removes what they registered. The step counts
// itself before it looks (both sequentially consistent): either the handler sees the count, or the step sees
// the flag.
std::atomic<int> g_steps{0};
std::atomic<bool> g_ending{false};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<bool>::is_always_lock_free);

double monotonic_seconds() noexcept {  // clock_gettime is async-signal-safe
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

extern "C" void on_signal(int sig) {
  g_ending.store(true);
  // At most 0.2 s: a step that waits on a lock this thread held when the signal came would never finish.
  const double until = monotonic_seconds() + 0.2;
  while (g_steps.load() > 0 && monotonic_seconds() < until) {
  }
  remove_staged_outputs();
  // End as the signal would have: the default action, re-raised (it is blocked in its handler until return).
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, sig);
  ::pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  ::raise(sig);
}

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

}  // namespace

void remove_staged_outputs() noexcept {
  for (int i = 0; i < kSlots; ++i)
    if (char* s = g_files[i].load()) ::unlink(s);
  // Folders nest (a/b/c): a pass removes the innermost empty ones; a few passes remove the rest.
  for (int pass = 0; pass < 8; ++pass) {
    bool removed = false;
    for (int i = kSlots - 1; i >= 0; --i)
      if (char* s = g_dirs[i].load(); s && ::rmdir(s) == 0) removed = true;
    if (!removed) break;
  }
}

void remove_staged_outputs_on_signals() {
  for (int sig : kSignals) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0 || (old.sa_flags & SA_SIGINFO) || old.sa_handler != SIG_DFL) continue;
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    for (int other : kSignals) sigaddset(&sa.sa_mask, other);  // one cleanup at a time
    ::sigaction(sig, &sa, nullptr);
  }
}

namespace detail {

StagingSignalsBlocked::StagingSignalsBlocked() {
  sigset_t set;
  sigemptyset(&set);
  for (int sig : kSignals) sigaddset(&set, sig);
  ::pthread_sigmask(SIG_BLOCK, &set, &old_);
  g_steps.fetch_add(1);
  if (g_ending.load()) {  // another thread is in the handler: no new step; the process ends shortly
    g_steps.fetch_sub(1);
    for (;;) ::pause();
  }
}

StagingSignalsBlocked::~StagingSignalsBlocked() {
  g_steps.fetch_sub(1);
  ::pthread_sigmask(SIG_SETMASK, &old_, nullptr);
}

void register_staged_file(const std::string& absolute) { put(g_files, absolute.c_str()); }
void unregister_staged_file(const std::string& absolute) { take(g_files, absolute.c_str()); }
void register_made_folder(const std::string& absolute) { put(g_dirs, absolute.c_str()); }
void unregister_made_folder(const std::string& absolute) { take(g_dirs, absolute.c_str()); }

}  // namespace detail
}  // namespace lspbd
