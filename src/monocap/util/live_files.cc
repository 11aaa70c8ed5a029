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

namespace {

// Claims a free slot of `states` for `path`, copies it into `paths`, then
// `publish(slot)` runs before the slot is published live; -1 when the path
// is empty, too long or every slot is taken.
template <typename Publish>
int ClaimSlot(std::atomic<int>* states, char (*paths)[kMaxLivePath], int slots,
              const std::filesystem::path& path, Publish&& publish) {
  const std::string& p = path.native();
  if (p.empty() || p.size() >= static_cast<size_t>(kMaxLivePath)) return -1;
  for (int i = 0; i < slots; ++i) {
    int expected = kFree;
    if (!states[i].compare_exchange_strong(expected, kFilling)) continue;
    std::memcpy(paths[i], p.c_str(), p.size() + 1);
    publish(i);
    states[i].store(kLive);
    return i;
  }
  return -1;
}

}  // namespace

LiveFile::LiveFile(const std::filesystem::path& path)
    : slot_(ClaimSlot(g_state, g_path, kMaxLiveFiles, path, [](int) {})) {}

LiveFile::~LiveFile() {
  if (slot_ >= 0) g_state[slot_].store(kFree);
}

void RemoveFolderIfLeftEmpty(const std::filesystem::path& folder) {
  ClaimSlot(g_folder_state, g_folder, kMaxLiveFolders, folder,
            [](int slot) { g_folder_order[slot].store(g_folder_count.fetch_add(1)); });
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
