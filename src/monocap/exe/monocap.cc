// monocap <command>: a thin dispatcher; every command lives in its own file.
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include "commands.h"
#include "monocap/util/error.h"

int main(int argc, char** argv) {
  using namespace monocap::cli;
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
    std::cerr << "monocap: error: " << e.what() << "\n";
    return kExitInput;
  } catch (const monocap::Interrupted& e) {
    std::cerr << "monocap: interrupted: " << e.what() << "\n";
    return e.exit_code();
  } catch (const std::exception& e) {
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
