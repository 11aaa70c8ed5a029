// The interactive report in a real browser: `monocap report` of a lifted
// demo run against its truth, opened in headless Chromium; the page's script
// must run to the end (it sets data-ready and data-frames on <body>) and
// build the error table. Skips when Chromium is not installed
// (scripts/install_deps.sh installs it).
#include <cstdio>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "test_support.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

std::string Browser() {
  for (const char* b : {"chromium", "chromium-browser", "google-chrome"}) {
    const std::string cmd = std::string("command -v ") + b + " >/dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) return b;
  }
  return {};
}

std::string Capture(const std::string& cmd) {
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return {};
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  pclose(pipe);
  return out;
}

TEST(ReportBrowser, ScriptRunsAndBuildsThePage) {
  const std::string browser = Browser();
  if (browser.empty()) GTEST_SKIP() << "needs Chromium (apt-get install chromium)";
  const fs::path dir = testing::MakeTempDir("report_browser");
  std::string out;
  // The demo's lifting: the spiral's 2D joints and their 3D truth.
  ASSERT_EQ(testing::RunCli("synth --spiral --frames 40 -o " + (dir / "sp").string(), &out), 0) << out;
  ASSERT_EQ(testing::RunCli("lift " + (dir / "sp" / "keypoints.json").string() +
                                " --focal-px 850 -o " + (dir / "lift").string(),
                            &out),
            0)
      << out;
  ASSERT_EQ(testing::RunCli("report " + (dir / "lift" / "poses.json").string() + " --truth " +
                                (dir / "sp" / "truth.json").string() + " -o " +
                                (dir / "rep").string(),
                            &out),
            0)
      << out;
  ASSERT_TRUE(fs::exists(dir / "rep" / "views.png"));
  ASSERT_TRUE(fs::exists(dir / "rep" / "trajectory.png"));
  const std::string dom =
      Capture(browser + " --headless=new --no-sandbox --disable-gpu --user-data-dir=" +
              (dir / "profile").string() + " --virtual-time-budget=3000 --dump-dom file://" +
              (dir / "rep" / "report.html").string() + " 2>/dev/null");
  EXPECT_NE(dom.find("data-ready=\"1\""), std::string::npos) << dom.substr(0, 2000);
  EXPECT_NE(dom.find("data-frames=\"40\""), std::string::npos);
  EXPECT_NE(dom.find("<table>"), std::string::npos) << "no error table";
  EXPECT_NE(dom.find("left_wrist</td>"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace monocap
