#include "test_support.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

namespace monocap::testing {

std::filesystem::path SharedDataDir() {
  if (const char* env = std::getenv("MONOCAP_SHARED_DATA")) {
    if (std::filesystem::is_directory(env)) return env;
  }
  const std::filesystem::path p = std::filesystem::path(MONOCAP_SOURCE_DIR) / ".." / "shared" / "data";
  if (std::filesystem::is_directory(p)) return std::filesystem::weakly_canonical(p);
  return {};
}

std::filesystem::path MakeTempDir(const std::string& prefix) {
  static std::mt19937_64 rng(std::random_device{}());
  for (;;) {
    auto p = std::filesystem::temp_directory_path() /
             (prefix + "-" + std::to_string(rng() % 100000000));
    if (std::filesystem::create_directory(p)) return p;
  }
}

SegmentAngles RandomAngles(std::mt19937& rng, double max_deg) {
  std::uniform_real_distribution<double> u(-max_deg, max_deg);
  const double d2r = std::numbers::pi / 180.0;
  SegmentAngles a{};
  for (int s = 0; s < kNumSegments; ++s) {
    a[s].alpha = u(rng) * d2r;
    if (IsVerticalSegment(s)) a[s].gamma = u(rng) * d2r;
    else a[s].beta = u(rng) * d2r;
  }
  return a;
}

int RunCli(const std::string& args, std::string* output) {
  const std::string cmd = std::string(MONOCAP_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return -1;
  std::array<char, 4096> buf;
  std::string out;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace monocap::testing
