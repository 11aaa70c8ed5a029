// monocap <command>: a thin dispatcher; every command lives in its own file.
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include "commands.h"
#include "monocap/util/error.h"
#include "monocap/util/live_files.h"

namespace {

// A signal that ends the process removes the temporary files being written
// (util/live_files.h), then ends it as the signal would have. track and
// lift --stream replace this with their own stop (util/stop_signals.h)
// while they run.
extern "C" void RemoveLiveFilesAndDie(int signal_number) {
  monocap::RemoveLiveFiles();
  // Said as the commands that stop cleanly say it (write(2): async-signal-safe).
  const char* message =
      signal_number == SIGINT
          ? "monocap: interrupted: ended by SIGINT (Ctrl-C); unfinished outputs not written\n"
      : signal_number == SIGTERM
          ? "monocap: interrupted: ended by SIGTERM; unfinished outputs not written\n"
          : "monocap: interrupted: ended by SIGHUP; unfinished outputs not written\n";
  ssize_t ignored = ::write(STDERR_FILENO, message, std::strlen(message));
  (void)ignored;
  std::signal(signal_number, SIG_DFL);
  std::raise(signal_number);
}

void RemoveLiveFilesOnSignals() {
  for (int s : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction current {};
    // A signal ignored when we started (nohup's SIGHUP) stays ignored.
    if (sigaction(s, nullptr, &current) == 0 && current.sa_handler == SIG_IGN) continue;
    struct sigaction action {};
    action.sa_handler = RemoveLiveFilesAndDie;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    sigaction(s, &action, nullptr);
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace monocap::cli;
  RemoveLiveFilesOnSignals();
  CLI::App app{"monocap: 3D human motion from one uncalibrated camera (Zou et al. 2009)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "monocap 0.1.0");
  RegisterLiftCommand(app);
  RegisterCalibrateCommand(app);
  RegisterProjectCommand(app);
  RegisterEvalCommand(app);
  RegisterDemoCommand(app);
  RegisterSynthCommand(app);
  RegisterTrackCommand(app);
  RegisterPose2simCommand(app);
  RegisterBaselinesCommand(app);
  RegisterMarkCommand(app);
  RegisterReportCommand(app);
  // An unknown command is named (CLI11 would say "A subcommand is required").
  if (argc >= 2 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* command : app.get_subcommands({})) {
      names += (names.empty() ? "" : ", ") + command->get_name();
      known = known || command->check_name(argv[1]);
    }
    if (!known) {
      std::cerr << "monocap: unknown command \"" << argv[1] << "\"; expected one of: " << names
                << "\nRun with --help for more information.\n";
      return kExitUsage;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  } catch (const monocap::InputError& e) {
    // A run that failed leaves no empty output folder it made (its
    // temporaries are gone already: their owners removed them unwinding).
    monocap::RemoveLiveFiles();
    std::cerr << "monocap: error: " << e.what() << "\n";
    return kExitInput;
  } catch (const monocap::Interrupted& e) {
    monocap::RemoveLiveFiles();
    std::cerr << "monocap: interrupted: " << e.what() << "\n";
    return e.exit_code();
  } catch (const std::exception& e) {
    monocap::RemoveLiveFiles();
    std::cerr << "monocap: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  // A report that could not be written (stdout a full disk, /dev/full) is
  // not a success: for eval and experiment without -o it is the output.
  std::cout.flush();
  if (!std::cout) {
    std::cerr << "monocap: error: could not write the report to the standard output (disk "
                 "full, or a closed file)\n";
    return kExitInput;
  }
  return kExitOk;
}
