#include "monocap/util/stop_signals.h"

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "monocap/util/live_files.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

TEST(StopSignals, TheFirstSignalAsksTheSecondEnds) {
  const fs::path temporary = fs::temp_directory_path() /
                             ("monocap-stop-signals-" + std::to_string(::getpid()) + ".partial-1");
  std::ofstream(temporary) << "x";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // In the child: no gtest assertions, the exit code says what happened.
    const LiveFile live(temporary);
    StopSignals stop;
    if (stop.Requested()) ::_exit(10);
    std::raise(SIGTERM);
    if (!stop.Requested() || stop.Signal() != SIGTERM || stop.Name() != "SIGTERM" ||
        stop.ExitCode() != 143)
      ::_exit(11);
    std::raise(SIGINT);  // the second: ends the process by SIGINT
    ::_exit(12);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit code " << WEXITSTATUS(status);
  EXPECT_EQ(WTERMSIG(status), SIGINT);
  EXPECT_FALSE(fs::exists(temporary)) << "the temporary file is removed";
  fs::remove(temporary);
}

TEST(StopSignals, RestoreGivesTheSignalsBackAndIgnoredOnesStayIgnored) {
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGHUP, SIG_IGN);  // as under nohup
    {
      StopSignals stop;
      std::raise(SIGHUP);
      if (stop.Requested()) ::_exit(20);  // ignored, not a request
      stop.Restore();
      std::raise(SIGINT);  // the default action again: the process ends
    }
    ::_exit(21);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit code " << WEXITSTATUS(status);
  EXPECT_EQ(WTERMSIG(status), SIGINT);
}

}  // namespace
}  // namespace monocap
