// Lifted frames that are not all in memory at once: a source the output
// writers read one frame at a time (LiftedFrameSource), and a temporary file
// that keeps frames as they come and reads them back in order
// (LiftedFrameSpill), so that a long run (monocap track) holds no
// per-frame results in memory while it goes.
//
// The spill file is "<folder>/frames.spill.partial-<pid>-<n>" (the pattern
// of WriteFileAtomically's temporaries) and is removed when the spill is
// destroyed; a run killed outright may leave it behind, as it may leave any
// "*.partial-*" file. Its records are raw bytes of this process's doubles
// (read back exactly), not a file format. Write and read errors throw
// InputError naming the spill file.
#pragma once

#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

#include "monocap/lifting/lifter.h"
#include "monocap/util/live_files.h"

namespace monocap {

// Lifted frames handed to a writer one at a time, in order. for_each(f)
// calls f on every frame; writers may call it more than once.
struct LiftedFrameSource {
  size_t size = 0;
  std::function<void(const std::function<void(const LiftedFrame&)>&)> for_each;
  // The frames of a vector (which must outlive the source).
  static LiftedFrameSource Of(const std::vector<LiftedFrame>& frames);
};

class LiftedFrameSpill {
 public:
  // Creates the spill file in `folder` (which must exist).
  explicit LiftedFrameSpill(const std::filesystem::path& folder);
  ~LiftedFrameSpill();
  LiftedFrameSpill(const LiftedFrameSpill&) = delete;
  LiftedFrameSpill& operator=(const LiftedFrameSpill&) = delete;

  void Add(const LiftedFrame& frame);
  size_t size() const { return size_; }
  // The frames added so far, read back from the file each time for_each is
  // called (the spill must outlive the source).
  LiftedFrameSource Source();
  const std::filesystem::path& path() const { return path_; }

 private:
  void Flush();

  std::filesystem::path path_;
  std::unique_ptr<LiveFile> live_;  // removed if a signal ends the run
  std::FILE* file_ = nullptr;
  size_t size_ = 0;
  std::vector<char> record_;
};

}  // namespace monocap
