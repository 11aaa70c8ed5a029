// Shared helpers for tests: where the shared evaluation data is, temporary
// folders, synthetic poses.
#pragma once

#include <filesystem>
#include <random>
#include <string>

#include "monocap/kinematics/kinematics.h"
#include "monocap/skeleton/skeleton.h"

namespace monocap::testing {

// ../shared/data beside the source tree, or MONOCAP_SHARED_DATA; empty path
// if absent (tests then GTEST_SKIP() saying why).
std::filesystem::path SharedDataDir();

// A fresh empty directory under the system temp dir, removed by the caller.
std::filesystem::path MakeTempDir(const std::string& prefix);

// A random, plausible pose: every segment's angles drawn uniformly within
// +-max_deg of the rest pose, pelvis at `pelvis`.
SegmentAngles RandomAngles(std::mt19937& rng, double max_deg);

// Runs the monocap CLI with arguments; returns its exit code, stdout+stderr in *output.
int RunCli(const std::string& args, std::string* output);

}  // namespace monocap::testing
