#include "monocap/util/live_files.h"

#include <unistd.h>

#include <atomic>
#include <cstring>

namespace monocap {
namespace {

enum SlotState : int { kFree = 0, kFilling = 1, kLive = 2 };

// Lock-free: a slot is claimed by compare-and-swap, filled, then published.
std::atomic<int> g_state[kMaxLiveFiles];
char g_path[kMaxLiveFiles][kMaxLivePath];
std::atomic<int> g_folder_state[kMaxLiveFolders];
char g_folder[kMaxLiveFolders][kMaxLivePath];
std::atomic<int> g_folder_order[kMaxLiveFolders];  // registration order, for the removal
std::atomic<int> g_folder_count{0};

static_assert(std::atomic<int>::is_always_lock_free, "signal handlers need lock-free atomics");

}  // namespace

LiveFile::LiveFile(const std::filesystem::path& path) {
  const std::string& p = path.native();
  if (p.empty() || p.size() >= static_cast<size_t>(kMaxLivePath)) return;
  for (int i = 0; i < kMaxLiveFiles; ++i) {
    int expected = kFree;
    if (!g_state[i].compare_exchange_strong(expected, kFilling)) continue;
    std::memcpy(g_path[i], p.c_str(), p.size() + 1);
    g_state[i].store(kLive);
    slot_ = i;
    return;
  }
}

LiveFile::~LiveFile() {
  if (slot_ >= 0) g_state[slot_].store(kFree);
}

void RemoveFolderIfLeftEmpty(const std::filesystem::path& folder) {
  const std::string& p = folder.native();
  if (p.empty() || p.size() >= static_cast<size_t>(kMaxLivePath)) return;
  for (int i = 0; i < kMaxLiveFolders; ++i) {
    int expected = kFree;
    if (!g_folder_state[i].compare_exchange_strong(expected, kFilling)) continue;
    std::memcpy(g_folder[i], p.c_str(), p.size() + 1);
    g_folder_order[i].store(g_folder_count.fetch_add(1));
    g_folder_state[i].store(kLive);
    return;
  }
}

void RemoveLiveFiles() {
  for (int i = 0; i < kMaxLiveFiles; ++i)
    if (g_state[i].load() == kLive) ::unlink(g_path[i]);
  // The folders, newest first (a folder before its parent); rmdir(2) fails
  // on a folder that is not empty, which then stays.
  const int n = g_folder_count.load();
  for (int k = n - 1; k >= 0; --k)
    for (int i = 0; i < kMaxLiveFolders; ++i)
      if (g_folder_state[i].load() == kLive && g_folder_order[i].load() == k) ::rmdir(g_folder[i]);
}

int LiveFileCount() {
  int n = 0;
  for (int i = 0; i < kMaxLiveFiles; ++i) n += g_state[i].load() == kLive;
  return n;
}

}  // namespace monocap
