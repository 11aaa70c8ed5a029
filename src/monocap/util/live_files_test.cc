#include "monocap/util/live_files.h"

#include <fstream>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

namespace monocap {
namespace {

namespace fs = std::filesystem;

TEST(LiveFiles, RemovesTheFilesStillLiveAndForgetsTheOthers) {
  const fs::path dir = fs::temp_directory_path() / "monocap-live-files-test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int before = LiveFileCount();
  const fs::path kept = dir / "kept.partial-1", removed = dir / "removed.partial-2";
  std::ofstream(kept) << "x";
  std::ofstream(removed) << "y";
  {
    const LiveFile finished(kept);  // written and renamed: forgotten here
    EXPECT_EQ(LiveFileCount(), before + 1);
  }
  const LiveFile live(removed);
  EXPECT_EQ(LiveFileCount(), before + 1);
  RemoveLiveFiles();
  EXPECT_TRUE(fs::exists(kept));
  EXPECT_FALSE(fs::exists(removed));
  fs::remove_all(dir);
}

TEST(LiveFiles, FoldersLeftEmptyAreRemovedOthersStay) {
  const fs::path dir = fs::temp_directory_path() / "monocap-live-folders-test";
  fs::remove_all(dir);
  fs::create_directories(dir / "empty" / "inner");
  fs::create_directories(dir / "full");
  std::ofstream(dir / "full" / "poses.json") << "{}";
  RemoveFolderIfLeftEmpty(dir / "empty");
  RemoveFolderIfLeftEmpty(dir / "empty" / "inner");  // newer: removed first
  RemoveFolderIfLeftEmpty(dir / "full");
  RemoveLiveFiles();
  EXPECT_FALSE(fs::exists(dir / "empty"));
  EXPECT_TRUE(fs::exists(dir / "full" / "poses.json"));
  fs::remove_all(dir);
}

TEST(LiveFiles, MoreThanTheTableHoldsAreLeftUntracked) {
  const int before = LiveFileCount();
  std::vector<std::unique_ptr<LiveFile>> files;
  for (int i = 0; i < kMaxLiveFiles + 5; ++i)
    files.push_back(std::make_unique<LiveFile>("/nonexistent/f" + std::to_string(i)));
  EXPECT_EQ(LiveFileCount(), kMaxLiveFiles);
  files.clear();
  EXPECT_EQ(LiveFileCount(), before);
  const LiveFile too_long(std::string(kMaxLivePath + 10, 'a'));
  EXPECT_EQ(LiveFileCount(), before);
}

}  // namespace
}  // namespace monocap
