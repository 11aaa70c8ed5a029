// Our BVH export read by an independent implementation: three.js's
// BVHLoader (tools/bvh_check/check_bvh.mjs) must place every joint where our
// forward kinematics put it. Skips when node or the tool's npm dependencies
// (npm ci --prefix tools/bvh_check) are absent.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "monocap/io/bvh.h"
#include "monocap/kinematics/kinematics.h"
#include "test_support.h"

namespace monocap {
namespace {

const std::filesystem::path kToolDir =
    std::filesystem::path(MONOCAP_SOURCE_DIR) / "tools" / "bvh_check";

// Why the check cannot run here, or empty.
std::string WhyNoThree() {
  if (std::system("command -v node >/dev/null 2>&1") != 0) return "node is not on PATH";
  if (!std::filesystem::exists(kToolDir / "node_modules" / "three" / "package.json")) {
    return "three.js is not installed in " + kToolDir.string() +
           " (run: npm ci --prefix tools/bvh_check)";
  }
  return "";
}

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

int RunCheck(const std::filesystem::path& bvh, const std::filesystem::path& poses,
             std::string* output) {
  const std::string cmd = "node " + ShellQuote((kToolDir / "check_bvh.mjs").string()) + " " +
                          ShellQuote(bvh.string()) + " " + ShellQuote(poses.string()) +
                          " --tol-m 0.001 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return -1;
  char buf[4096];
  size_t n;
  output->clear();
  while ((n = fread(buf, 1, sizeof(buf), pipe)) > 0) output->append(buf, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class BvhThreeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const std::string why = WhyNoThree(); !why.empty()) GTEST_SKIP() << why;
    dir_ = testing::MakeTempDir("monocap-bvh-three");
    std::mt19937 rng(2024);
    const Skeleton skeleton = Skeleton().WithHeightMetres(1.7);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    for (int i = 0; i < 6; ++i) {
      LiftedFrame f;
      f.index = i;
      f.angles = testing::RandomAngles(rng, 120.0);
      const JointPositions joints =
          ForwardKinematics(Eigen::Vector3d(u(rng), u(rng), 3.5 + u(rng)), f.angles, skeleton);
      for (int j = 0; j < kNumJoints; ++j) {
        f.joints[j].valid = true;
        f.joints[j].camera = joints[j];
      }
      frames_.push_back(f);
    }
    WriteBvh(dir_ / "motion.bvh", BvhFromLifted(frames_, skeleton, 30.0));
  }
  void TearDown() override {
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }

  // {"frames":[{"index":i,"joints":{"<joint>":{"camera":[X,Y,Z],"valid":true}}}]}
  nlohmann::json PosesJson() const {
    nlohmann::json frames = nlohmann::json::array();
    for (const LiftedFrame& f : frames_) {
      nlohmann::json joints = nlohmann::json::object();
      for (int j = 0; j < kNumJoints; ++j) {
        const Eigen::Vector3d& c = f.joints[j].camera;
        joints[std::string(JointName(j))] = {{"camera", {c.x(), c.y(), c.z()}}, {"valid", true}};
      }
      frames.push_back({{"index", f.index}, {"joints", joints}});
    }
    return {{"frames", frames}};
  }
  void WriteJson(const std::filesystem::path& path, const nlohmann::json& json) const {
    std::ofstream out(path);
    out << json.dump(2);
  }

  std::filesystem::path dir_;
  std::vector<LiftedFrame> frames_;
};

TEST_F(BvhThreeTest, ThreeJsBvhLoaderAgreesWithOurForwardKinematics) {
  WriteJson(dir_ / "poses.json", PosesJson());
  std::string output;
  EXPECT_EQ(RunCheck(dir_ / "motion.bvh", dir_ / "poses.json", &output), 0) << output;
  EXPECT_NE(output.find("96 joint positions compared"), std::string::npos) << output;
}

TEST_F(BvhThreeTest, CheckFailsWhenAJointIsOffBy5mm) {
  nlohmann::json poses = PosesJson();
  poses["frames"][3]["joints"]["left_elbow"]["camera"][2] =
      poses["frames"][3]["joints"]["left_elbow"]["camera"][2].get<double>() + 0.005;
  WriteJson(dir_ / "poses.json", poses);
  std::string output;
  EXPECT_EQ(RunCheck(dir_ / "motion.bvh", dir_ / "poses.json", &output), 1) << output;
  EXPECT_NE(output.find("frame 3 joint left_elbow"), std::string::npos) << output;
}

}  // namespace
}  // namespace monocap
