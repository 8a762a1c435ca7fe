#pragma once
// The registry behind remove_staged_outputs_on_signals (lspbd/io/cleanup.hpp): io.cpp registers each
// temporary file and made folder (absolute paths) while it exists, with the signals blocked around the
// step that makes or renames it, so that a handler never sees a half-done step.
#include <signal.h>

#include <string>

namespace lspbd::detail {

//! SIGINT, SIGTERM and SIGHUP held back for this object's lifetime (delivered when it ends), in this thread; and,
//! for a handler running in another thread, the step counted as under way (the handler waits for it), or, if
//! that handler has begun, not started at all (the thread waits for the process's end).
class StagingSignalsBlocked {
 public:
  StagingSignalsBlocked();
  ~StagingSignalsBlocked();
  StagingSignalsBlocked(const StagingSignalsBlocked&) = delete;
  StagingSignalsBlocked& operator=(const StagingSignalsBlocked&) = delete;

 private:
  sigset_t old_;
};

void register_staged_file(const std::string& absolute);
void unregister_staged_file(const std::string& absolute);
void register_made_folder(const std::string& absolute);
void unregister_made_folder(const std::string& absolute);

}  // namespace lspbd::detail
