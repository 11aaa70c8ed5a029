// The CLI's commands. Each Register*Command adds a subcommand to the app
// whose callback parses nothing further and calls the library.
//
// Exit codes (docs/cli.md): 0 success, 1 internal error, 2 usage error,
// 3 input error (a file, value or frame the user gave), 128 + the signal's
// number when a signal stopped the run (130 Ctrl-C, 143 SIGTERM, 129 SIGHUP).
#pragma once

#include <CLI/CLI.hpp>

namespace monocap::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitInput = 3;
inline constexpr int kExitInterrupted = 130;  // Ctrl-C (SIGINT)

void RegisterLiftCommand(CLI::App& app);
void RegisterCalibrateCommand(CLI::App& app);
void RegisterProjectCommand(CLI::App& app);
void RegisterEvalCommand(CLI::App& app);
void RegisterDemoCommand(CLI::App& app);
void RegisterSynthCommand(CLI::App& app);
void RegisterTrackCommand(CLI::App& app);
void RegisterPose2simCommand(CLI::App& app);
void RegisterBaselinesCommand(CLI::App& app);
void RegisterMarkCommand(CLI::App& app);
void RegisterReportCommand(CLI::App& app);

}  // namespace monocap::cli
