#include "monocap/util/stop_signals.h"

#include "monocap/util/live_files.h"

namespace monocap {
namespace {

constexpr int kSignals[3] = {SIGINT, SIGTERM, SIGHUP};
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void OnStopSignal(int signal_number) {
  if (g_stop_signal == 0) {
    g_stop_signal = signal_number;
    return;
  }
  // A second signal: the user will not wait for the run to wind down.
  RemoveLiveFiles();
  std::signal(signal_number, SIG_DFL);
  std::raise(signal_number);
}

}  // namespace

StopSignals::StopSignals() {
  g_stop_signal = 0;
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: a waiting read is interrupted
  for (int i = 0; i < 3; ++i) {
    // A signal ignored when we started (nohup's SIGHUP) stays ignored.
    struct sigaction current {};
    if (sigaction(kSignals[i], nullptr, &current) == 0 && current.sa_handler == SIG_IGN) continue;
    installed_[i] = sigaction(kSignals[i], &action, &previous_[i]) == 0;
  }
}

StopSignals::~StopSignals() { Restore(); }

bool StopSignals::Requested() const { return g_stop_signal != 0; }

int StopSignals::Signal() const { return g_stop_signal; }

std::string StopSignals::Name() const {
  switch (g_stop_signal) {
    case SIGINT: return "Ctrl-C";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "no signal";
  }
}

int StopSignals::ExitCode() const { return 128 + g_stop_signal; }

void StopSignals::Restore() {
  for (int i = 0; i < 3; ++i) {
    if (installed_[i]) sigaction(kSignals[i], &previous_[i], nullptr);
    installed_[i] = false;
  }
}

}  // namespace monocap
