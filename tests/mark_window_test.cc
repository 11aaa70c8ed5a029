// The marking window end to end: `monocap mark` in a real window under
// Xvfb, driven by xdotool (mouse clicks at the joints, keys), compared with
// the initialisation file the clicks came from. Skips when Xvfb or xdotool
// is not installed (scripts/install_deps.sh installs both).
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "monocap/io/init_io.h"
#include "monocap/marking/marking_session.h"
#include "test_support.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int Shell(const std::string& cmd) { return std::system(("bash -c '" + cmd + "'").c_str()); }

class MarkWindowTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::system("command -v Xvfb >/dev/null 2>&1 && command -v xdotool >/dev/null 2>&1") != 0)
      GTEST_SKIP() << "needs Xvfb and xdotool (apt-get install xvfb xdotool)";
    dir_ = testing::MakeTempDir("mark_window");
    // Xvfb picks a free display and writes its number to fd 3.
    const std::string start = "Xvfb -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp 3>" +
                              (dir_ / "display").string() + " >" + (dir_ / "xvfb.log").string() +
                              " 2>&1 & echo $! >" + (dir_ / "xvfb.pid").string();
    ASSERT_EQ(Shell(start), 0);
    for (int i = 0; i < 100 && display_.empty(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      std::string d = ReadText(dir_ / "display");
      while (!d.empty() && (d.back() == '\n' || d.back() == ' ')) d.pop_back();
      if (!d.empty()) display_ = ":" + d;
    }
    ASSERT_FALSE(display_.empty()) << "Xvfb did not start: " << ReadText(dir_ / "xvfb.log");
    std::string out;
    ASSERT_EQ(testing::RunCli("synth --spiral --frames 32 -o " + (dir_ / "sp").string(), &out), 0)
        << out;
  }
  void TearDown() override {
    if (!dir_.empty()) {
      Shell("kill $(cat " + (dir_ / "xvfb.pid").string() + ") 2>/dev/null; true");
      fs::remove_all(dir_);
    }
  }
  // Starts `monocap mark ARGS` on the virtual display; returns the window id.
  std::string StartMark(const std::string& args) {
    const std::string cmd = "(DISPLAY=" + display_ + " ASAN_OPTIONS=detect_leaks=0 " +
                            std::string(MONOCAP_CLI) + " mark " + args + " >" +
                            (dir_ / "mark.log").string() + " 2>&1; echo $? >" +
                            (dir_ / "mark.rc").string() + ") &";
    EXPECT_EQ(Shell(cmd), 0);
    const std::string wid_file = (dir_ / "wid").string();
    // --onlyvisible: the window is mapped, not only named; then a moment
    // for the toolkit to start taking events (on a loaded machine the
    // first synthetic key could otherwise be lost).
    Shell("DISPLAY=" + display_ + " timeout 60 xdotool search --sync --onlyvisible --name " +
          "\"monocap mark\" | head -1 >" + wid_file);
    std::string wid = ReadText(wid_file);
    while (!wid.empty() && wid.back() == '\n') wid.pop_back();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    return wid;
  }
  void Xdo(const std::string& args) {
    ASSERT_EQ(Shell("DISPLAY=" + display_ + " xdotool " + args), 0) << args;
  }
  // Waits for `monocap mark` to exit (up to `tenths` x 0.1 s); its exit
  // code, or -1.
  int WaitMark(int tenths = 600) {
    for (int i = 0; i < tenths; ++i) {
      const std::string rc = ReadText(dir_ / "mark.rc");
      if (!rc.empty()) return std::stoi(rc);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return -1;
  }

  fs::path dir_;
  std::string display_;
};

TEST_F(MarkWindowTest, ClickingTheJointsWritesThem) {
  const InitFile truth = ReadInitFile(dir_ / "sp" / "init.json");
  const fs::path out = dir_ / "marked.json";
  const std::string wid = StartMark((dir_ / "sp" / "video.mp4").string() + " -o " + out.string());
  ASSERT_FALSE(wid.empty()) << "no window: " << ReadText(dir_ / "mark.log");
  // A press before anything is marked, outside the image (on the banner),
  // is ignored; then every joint in the window's order.
  Xdo("mousemove --window " + wid + " 5 5 click 1");
  for (int j : MarkingSession::MarkingOrder()) {
    const int x = static_cast<int>(std::lround(truth.joints[j].x()));
    const int y = static_cast<int>(std::lround(truth.joints[j].y())) + MarkingSession::kBannerHeight;
    Xdo("mousemove --window " + wid + " " + std::to_string(x) + " " + std::to_string(y) +
        " click 1");
    std::this_thread::sleep_for(std::chrono::milliseconds(80));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  Xdo("key --window " + wid + " Return");
  ASSERT_EQ(WaitMark(), 0) << ReadText(dir_ / "mark.log");
  const InitFile marked = ReadInitFile(out);
  EXPECT_EQ(marked.width, truth.width);
  EXPECT_EQ(marked.height, truth.height);
  EXPECT_EQ(marked.frame, 0);
  for (int j = 0; j < kNumJoints; ++j)
    EXPECT_LT((marked.joints[j] - truth.joints[j]).norm(), 0.75) << JointName(j);
}

TEST_F(MarkWindowTest, EscapeCancelsAndWritesNothing) {
  const fs::path out = dir_ / "marked.json";
  const std::string wid = StartMark((dir_ / "sp" / "video.mp4").string() + " -o " + out.string());
  ASSERT_FALSE(wid.empty()) << "no window: " << ReadText(dir_ / "mark.log");
  Xdo("mousemove --window " + wid + " 300 200 click 1");
  // Enter with 15 joints missing does not save.
  Xdo("key --window " + wid + " Return");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_TRUE(ReadText(dir_ / "mark.rc").empty()) << "saved an incomplete marking";
  // Escape, again if a loaded machine lost the key (the window is still
  // there and nothing was written).
  int rc = -1;
  for (int attempt = 0; attempt < 5 && rc < 0; ++attempt) {
    // (Not Xdo: a window that closed meanwhile is no failure.)
    Shell("DISPLAY=" + display_ + " xdotool key --window " + wid + " Escape 2>/dev/null; true");
    rc = WaitMark(50);
  }
  EXPECT_EQ(rc, 130) << ReadText(dir_ / "mark.log");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(ReadText(dir_ / "mark.log").find("marking cancelled"), std::string::npos);
}

// Without a display the command says so and exits 3, whatever is wrong:
// no DISPLAY, nothing listening there, or a server that refuses the client
// (Qt aborted the process with SIGABRT there until session 23).
TEST(MarkWithoutADisplay, SaysWhyAndExitsWithAnInputError) {
  const fs::path dir = testing::MakeTempDir("mark_no_display");
  std::string out;
  ASSERT_EQ(testing::RunCli("synth --spiral --frames 4 --lead-in-frames 1 -o " +
                                (dir / "sp").string(), &out),
            0)
      << out;
  const std::string args = "mark " + (dir / "sp" / "video.mp4").string() + " -o " +
                           (dir / "init.json").string();
  const char* saved = std::getenv("DISPLAY");
  const std::string saved_display = saved ? saved : "";
  ::unsetenv("WAYLAND_DISPLAY");
  ::unsetenv("DISPLAY");
  EXPECT_EQ(testing::RunCli(args, &out), 3) << out;
  EXPECT_NE(out.find("no display (DISPLAY is not set)"), std::string::npos) << out;
  // A display number nobody uses, and a server there that accepts the
  // socket and closes it at once.
  fs::create_directories("/tmp/.X11-unix");
  int number = 900;
  while (number < 1000 && fs::exists("/tmp/.X11-unix/X" + std::to_string(number))) ++number;
  ASSERT_LT(number, 1000);
  const std::string socket_path = "/tmp/.X11-unix/X" + std::to_string(number);
  ::setenv("DISPLAY", (":" + std::to_string(number)).c_str(), 1);
  EXPECT_EQ(testing::RunCli(args, &out), 3) << out;
  EXPECT_NE(out.find("nothing listens on " + socket_path), std::string::npos) << out;
  const int server = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(server, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, socket_path.c_str(), sizeof(addr.sun_path) - 1);
  ASSERT_EQ(::bind(server, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)), 0);
  ASSERT_EQ(::listen(server, 8), 0);
  std::atomic<bool> done{false};
  std::thread refuse([&] {
    while (!done) {
      pollfd p{server, POLLIN, 0};
      if (::poll(&p, 1, 50) > 0) {
        const int client = ::accept(server, nullptr, nullptr);
        if (client >= 0) ::close(client);
      }
    }
  });
  const int code = testing::RunCli(args, &out);
  done = true;
  refuse.join();
  ::close(server);
  fs::remove(socket_path);
  if (saved) ::setenv("DISPLAY", saved_display.c_str(), 1);
  else ::unsetenv("DISPLAY");
  EXPECT_EQ(code, 3) << out;
  EXPECT_NE(out.find("the X server refused the connection"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "init.json"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace monocap
