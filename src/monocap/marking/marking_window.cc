#include "monocap/marking/marking_window.h"

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <cstring>

#include <dlfcn.h>
#include <netdb.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <opencv2/highgui.hpp>

#include "monocap/util/error.h"

namespace monocap {
namespace {

struct MouseState {
  MarkingSession* session = nullptr;
  double scale = 1.0;
  Eigen::Vector2d last{0, 0};
  bool down = false;
};

void OnMouse(int event, int x, int y, int flags, void* data) {
  auto* m = static_cast<MouseState*>(data);
  y -= MarkingSession::kBannerHeight;
  const Eigen::Vector2d px((x + 0.5) / m->scale - 0.5, (y + 0.5) / m->scale - 0.5);
  m->last = px;
  switch (event) {
    case cv::EVENT_LBUTTONDOWN:
      m->down = true;
      m->session->Press(px);
      break;
    case cv::EVENT_MOUSEMOVE:
      if (m->down && (flags & cv::EVENT_FLAG_LBUTTON)) m->session->Drag(px);
      break;
    case cv::EVENT_LBUTTONUP:
      if (m->down) m->session->Release();
      m->down = false;
      break;
    default:
      break;
  }
}

}  // namespace

std::string MarkingWindowOptions::Check() const {
  if (max_display_width < 100 || max_display_height < 100)
    return "the display limits must be at least 100 x 100 pixels";
  return {};
}

// Empty when the X server that `display` ("[host]:N[.screen]") names
// accepts a connection on its socket (local: /tmp/.X11-unix/XN, or the
// abstract socket of that name; remote: TCP port 6000 + N); else why not.
static std::string XDisplayUnreachable(const std::string& display) {
  const size_t colon = display.rfind(':');
  if (colon == std::string::npos) return "not of the form [host]:N";
  const std::string host = display.substr(0, colon);
  const int number = std::atoi(display.c_str() + colon + 1);
  if (host.empty() || host == "unix") {
    const std::string path = "/tmp/.X11-unix/X" + std::to_string(number);
    for (bool abstract : {false, true}) {
      const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
      if (fd < 0) return "no socket";
      sockaddr_un addr{};
      addr.sun_family = AF_UNIX;
      std::strncpy(addr.sun_path + (abstract ? 1 : 0), path.c_str(), sizeof(addr.sun_path) - 2);
      const socklen_t len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) +
                                                   (abstract ? 1 : 0) + path.size() + (abstract ? 0 : 1));
      const bool ok = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), len) == 0;
      ::close(fd);
      if (ok) return {};
    }
    return "nothing listens on " + path;
  }
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const std::string port = std::to_string(6000 + number);
  if (::getaddrinfo(host.c_str(), port.c_str(), &hints, &found) != 0 || !found)
    return "unknown host " + host;
  bool ok = false;
  for (addrinfo* a = found; a && !ok; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) continue;
    ok = ::connect(fd, a->ai_addr, a->ai_addrlen) == 0;
    ::close(fd);
  }
  ::freeaddrinfo(found);
  return ok ? std::string() : "nothing listens on " + host + ":" + port;
}

// Empty when the X server `display` names accepts a client as Qt will
// connect (libxcb, loaded at run time as Qt's platform plugin loads it:
// authorisation included), or when that cannot be tried; else why not. A
// server that listens but refuses the client made Qt abort (SIGABRT).
static std::string XDisplayRefuses(const std::string& display) {
  void* xcb = ::dlopen("libxcb.so.1", RTLD_LAZY | RTLD_LOCAL);
  if (!xcb) return {};
  using Connect = void* (*)(const char*, int*);
  using HasError = int (*)(void*);
  using Disconnect = void (*)(void*);
  const auto connect = reinterpret_cast<Connect>(::dlsym(xcb, "xcb_connect"));
  const auto has_error = reinterpret_cast<HasError>(::dlsym(xcb, "xcb_connection_has_error"));
  const auto disconnect = reinterpret_cast<Disconnect>(::dlsym(xcb, "xcb_disconnect"));
  std::string why;
  if (connect && has_error && disconnect) {
    void* connection = connect(display.c_str(), nullptr);
    // (xcb_connect returns an error object, never null, on failure.)
    if (const int error = connection ? has_error(connection) : -1; error != 0)
      why = "the X server refused the connection (xcb error " + std::to_string(error) +
            "; its authorisation, XAUTHORITY, or a server that is not X)";
    if (connection) disconnect(connection);
  }
  ::dlclose(xcb);
  return why;
}

double DisplayScale(int width, int height, const MarkingWindowOptions& o) {
  return std::min({1.0, static_cast<double>(o.max_display_width) / width,
                   static_cast<double>(o.max_display_height - MarkingSession::kBannerHeight) /
                       height});
}

MarkingOutcome RunMarkingWindow(const cv::Mat& frame, MarkingSession* session,
                                const MarkingWindowOptions& o) {
  if (const std::string e = o.Check(); !e.empty()) ThrowInputError("marking window: ", e);
  MONOCAP_CHECK(session != nullptr, "marking window: no session");
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((!display || !*display) && (!wayland || !*wayland))
    ThrowInputError("marking window: no display (DISPLAY is not set); run it on a desktop, "
                    "under xvfb-run, or write the initialisation file by hand (docs/formats.md)");
  // Qt aborts the process when it cannot reach the X server DISPLAY names:
  // try its socket first and say so as an input error.
  if (display && *display && (!wayland || !*wayland)) {
    std::string e = XDisplayUnreachable(display);
    if (e.empty()) e = XDisplayRefuses(display);
    if (!e.empty())
      ThrowInputError("marking window: cannot reach the display DISPLAY=", display, " (", e,
                      "); run it on a desktop, under xvfb-run, or write the initialisation "
                      "file by hand (docs/formats.md)");
  }
  MouseState mouse;
  mouse.session = session;
  mouse.scale = DisplayScale(frame.cols, frame.rows, o);
  bool rectangles = o.rectangles;
  try {
    cv::namedWindow(o.title, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);
  } catch (const cv::Exception& e) {
    ThrowInputError("marking window: cannot open a window: ", e.what());
  }
  cv::setMouseCallback(o.title, OnMouse, &mouse);
  MarkingOutcome outcome = MarkingOutcome::kCancelled;
  bool shown = false;
  for (;;) {
    cv::imshow(o.title, session->Draw(frame, mouse.scale, rectangles));
    const int key = cv::waitKeyEx(30);
    // The window closed by its frame's button (after it was shown once).
    if (shown && cv::getWindowProperty(o.title, cv::WND_PROP_VISIBLE) < 1) break;
    shown = true;
    if (key < 0) continue;
    const int k = key & 0xFFFF;
    if (k == 27 || k == 'q') break;
    if (k == 13 || k == 10 || k == 0xFF0D || k == 0xFF8D || k == 's') {
      if (session->Complete()) {
        outcome = MarkingOutcome::kSaved;
        break;
      }
      continue;  // the banner says what is missing
    }
    if (k == 'u' || k == 8 || k == 0xFF08) session->Undo();
    else if (k == 'n') session->Select(+1);
    else if (k == 'p') session->Select(-1);
    else if (k == '[') session->StepWidth(mouse.last, false);
    else if (k == ']') session->StepWidth(mouse.last, true);
    else if (k == 'r') rectangles = !rectangles;
  }
  cv::destroyWindow(o.title);
  cv::waitKey(1);
  return outcome;
}

}  // namespace monocap
