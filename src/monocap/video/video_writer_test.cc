#include "monocap/video/video_writer.h"

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "monocap/util/error.h"
#include "monocap/video/video_source.h"
#include "test_support.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

int CountPartialFiles(const fs::path& dir) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().filename().string().find(".partial-") != std::string::npos) ++n;
  return n;
}

TEST(VideoWriterTest, WritesToATemporaryFileAndRenamesOnClose) {
  const fs::path dir = testing::MakeTempDir("monocap-vwriter");
  const fs::path path = dir / "out.mp4";
  {
    VideoWriter writer(path, 64, 48, 25.0);
    writer.Write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 0, 255)));
    writer.Write(cv::Mat(48, 64, CV_8UC1, cv::Scalar(128)));  // grey is converted
    EXPECT_EQ(writer.frames_written(), 2);
    EXPECT_FALSE(fs::exists(path));
    EXPECT_EQ(CountPartialFiles(dir), 1);
    writer.Close();
    EXPECT_TRUE(fs::exists(path));
    EXPECT_EQ(CountPartialFiles(dir), 0);
  }
  auto source = VideoSource::Open(path);
  VideoFrame frame;
  int n = 0;
  while (source->Next(&frame)) ++n;
  EXPECT_EQ(n, 2);
  EXPECT_NEAR(source->fps(), 25.0, 0.01);
  fs::remove_all(dir);
}

TEST(VideoWriterTest, DestructorWithoutCloseRemovesTheTemporaryFile) {
  const fs::path dir = testing::MakeTempDir("monocap-vwriter");
  const fs::path path = dir / "out.mp4";
  {
    VideoWriter writer(path, 64, 48, 30.0);
    writer.Write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(10, 20, 30)));
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(CountPartialFiles(dir), 0);
  fs::remove_all(dir);
}

TEST(VideoWriterTest, WrongFrameSizeAndBadPathsAreInputErrors) {
  const fs::path dir = testing::MakeTempDir("monocap-vwriter");
  {
    VideoWriter writer(dir / "out.mp4", 64, 48, 30.0);
    try {
      writer.Write(cv::Mat(40, 64, CV_8UC3, cv::Scalar::all(0)));
      FAIL() << "expected an InputError";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("out.mp4"), std::string::npos) << m;
      EXPECT_NE(m.find("64x40"), std::string::npos) << m;
      EXPECT_NE(m.find("64x48"), std::string::npos) << m;
    }
  }
  EXPECT_THROW(VideoWriter(dir / "missing" / "out.mp4", 64, 48, 30.0), InputError);
  EXPECT_THROW(VideoWriter(dir / "out.mp4", 0, 48, 30.0), InputError);
  EXPECT_THROW(VideoWriter(dir / "out.mp4", 64, 48, 0.0), InputError);
  EXPECT_THROW(VideoWriter(dir / "noextension", 64, 48, 30.0), InputError);
  EXPECT_EQ(CountPartialFiles(dir), 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace monocap
