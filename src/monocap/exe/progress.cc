#include "progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>

namespace monocap::cli {
namespace {

std::string Clock(double seconds) {
  if (!(seconds >= 0) || seconds > 359999) return "--:--";
  const int s = static_cast<int>(seconds + 0.5);
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%d:%02d:%02d", s / 3600, (s / 60) % 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%02d:%02d", s / 60, s % 60);
  return buf;
}

}  // namespace

ProgressBar::ProgressBar(int total) : total_(total), enabled_(isatty(STDERR_FILENO)) {
  start_ = last_ = std::chrono::steady_clock::now();  // first drawn after 100 ms
}

void ProgressBar::Update(int done, bool force) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double fps = elapsed > 0 ? done / elapsed : 0.0;
  std::string bar;
  std::string count = std::to_string(done);
  std::string left = "--:--";
  if (total_ > 0) {
    const int width = 30;
    const int fill = std::min(width, static_cast<int>(static_cast<double>(done) / total_ * width));
    bar = "[" + std::string(fill, '=') + std::string(width - fill, ' ') + "] ";
    count += "/" + std::to_string(total_);
    if (fps > 0) left = Clock((total_ - done) / fps);
  }
  std::fprintf(stderr, "\r%sframe %s  %.1f fps  %s left   ", bar.c_str(), count.c_str(), fps,
               left.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::Finish() {
  if (drawn_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

}  // namespace monocap::cli
