// Temporary files a run is writing, to be removed if a signal ends it.
//
// Conventions: an output is written to a temporary file beside it and
// renamed over it when whole (io/atomic_file.h, video/video_writer.h); a
// lifting spills its frames to a temporary file (io/frame_spill.h). Each is
// a LiveFile while it exists under its temporary name. A signal that ends
// the process (Ctrl-C, SIGTERM, SIGHUP in a command that does not stop
// cleanly on its own) calls RemoveLiveFiles() from its handler, so that no
// "*.partial-*" file is left behind. RemoveLiveFiles is async-signal-safe
// (unlink(2) of fixed buffers); at most kMaxLiveFiles are tracked at once,
// the rest are left as before (best effort), as are paths longer than
// kMaxLivePath bytes.
#pragma once

#include <filesystem>

namespace monocap {

inline constexpr int kMaxLiveFiles = 64;
inline constexpr int kMaxLivePath = 4096;

class LiveFile {
 public:
  explicit LiveFile(const std::filesystem::path& path);
  ~LiveFile();  // forgets the path (the file itself is not touched)
  LiveFile(const LiveFile&) = delete;
  LiveFile& operator=(const LiveFile&) = delete;

 private:
  int slot_ = -1;
};

// A folder this run created (an output folder and the parents it lacked):
// RemoveLiveFiles() also removes it if it is empty by then, so that a run
// a signal ends early leaves no empty folder. Registered for the rest of
// the process (a folder that holds outputs is not empty, so it stays); at
// most kMaxLiveFolders, best effort as above.
inline constexpr int kMaxLiveFolders = 16;
void RemoveFolderIfLeftEmpty(const std::filesystem::path& folder);

// Removes every live file, then every registered folder left empty (the
// most recently registered first); async-signal-safe.
void RemoveLiveFiles();
// How many paths are tracked now (for tests).
int LiveFileCount();

}  // namespace monocap
