// StopSignals: how a long command (track, lift --stream) is asked to stop.
//
// Conventions: Ctrl-C (SIGINT), SIGTERM (kill, a process manager, a job
// scheduler's time limit) and SIGHUP (the terminal closed) all ask the run to
// stop between frames; the command then writes what is done, marks it
// incomplete (metadata.complete false) and exits with 128 + the signal's
// number (130, 143, 129), as a shell reports a process the signal ended. A
// second signal ends the process at once, by that signal, the temporary
// files being written removed (util/live_files.h) and nothing more. The
// handlers are installed without SA_RESTART, so a blocking read returns
// EINTR. Only one StopSignals is active at a time (the handler's state is
// process-wide); Restore() (or the destructor) puts the previous handlers back.
#pragma once

#include <csignal>
#include <string>

namespace monocap {

class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  // True once one of the signals has come (it stays true after Restore()).
  bool Requested() const;
  // The signal that came first (0 before any).
  int Signal() const;
  // How a user would name it: "Ctrl-C", "SIGTERM" or "SIGHUP".
  std::string Name() const;
  // 128 + the signal's number.
  int ExitCode() const;
  // The previous handlers again: a later signal acts as it did before.
  void Restore();

 private:
  struct sigaction previous_[3];
  bool installed_[3] = {false, false, false};
};

}  // namespace monocap
