#include "monocap/video/video_source.h"

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "monocap/util/error.h"
#include "monocap/video/video_writer.h"
#include "test_support.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 160, kHeight = 120, kFrames = 24;

// Frame i: a colour that changes with i and a moving square, so frames differ.
cv::Mat TestFrame(int i, cv::Size size = {kWidth, kHeight}) {
  cv::Mat image(size, CV_8UC3, cv::Scalar(40 + 8 * i, 120, 200 - 6 * i));
  cv::rectangle(image, cv::Rect(5 + 4 * i, 30, 30, 30), cv::Scalar(255, 255, 255), cv::FILLED);
  return image;
}

class VideoSourceTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("monocap-video"); }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path WriteTestVideo(const std::string& name) {
    const fs::path path = dir_ / name;
    VideoWriter writer(path, kWidth, kHeight, 30.0);
    for (int i = 0; i < kFrames; ++i) writer.Write(TestFrame(i));
    writer.Close();
    return path;
  }

  static std::vector<char> ReadBytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<char>(std::istreambuf_iterator<char>(in), {});
  }
  static void WriteBytes(const fs::path& path, const std::vector<char>& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }

  // A damaged input must either be refused with an InputError naming the
  // file or be read to the end without a crash; returns the frames read (-1
  // when refused) and the message.
  static int ReadAllOrRefuse(const fs::path& path, std::string* message) {
    try {
      auto source = VideoSource::Open(path);
      VideoFrame frame;
      int n = 0;
      int last = -1;
      while (source->Next(&frame)) {
        EXPECT_EQ(frame.image.type(), CV_8UC3);
        EXPECT_EQ(frame.image.cols, source->width());
        EXPECT_GT(frame.index, last);
        last = frame.index;
        ++n;
      }
      *message = source->report().BriefReport();
      return n;
    } catch (const InputError& e) {
      *message = e.what();
      EXPECT_NE(message->find(path.filename().string()), std::string::npos) << *message;
      return -1;
    }
  }

  fs::path dir_;
};

TEST_F(VideoSourceTest, ReadsBackWhatTheWriterWrote) {
  const fs::path path = WriteTestVideo("clip.mp4");
  ASSERT_TRUE(fs::exists(path));
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().string().find(".partial-"), std::string::npos) << entry.path();
  auto source = VideoSource::Open(path);
  EXPECT_EQ(source->width(), kWidth);
  EXPECT_EQ(source->height(), kHeight);
  EXPECT_NEAR(source->fps(), 30.0, 0.01);
  EXPECT_EQ(source->source(), path.string());
  VideoFrame frame;
  int n = 0;
  while (source->Next(&frame)) {
    EXPECT_EQ(frame.index, n);
    ASSERT_EQ(frame.image.type(), CV_8UC3);
    // Lossy codec: compare the mean colour of a flat area.
    const cv::Scalar got = cv::mean(frame.image(cv::Rect(120, 80, 30, 30)));
    const cv::Scalar want = cv::mean(TestFrame(n)(cv::Rect(120, 80, 30, 30)));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 12.0) << "frame " << n;
    ++n;
  }
  EXPECT_EQ(n, kFrames);
  EXPECT_TRUE(source->report().skipped_frames.empty());
  EXPECT_EQ(source->report().BriefReport(), "every frame read");
}

TEST_F(VideoSourceTest, TruncatedFileIsRefusedOrReadPartly) {
  const fs::path path = WriteTestVideo("clip.mp4");
  std::vector<char> bytes = ReadBytes(path);
  bytes.resize(bytes.size() / 2);
  const fs::path cut = dir_ / "truncated.mp4";
  WriteBytes(cut, bytes);
  std::string message;
  const int n = ReadAllOrRefuse(cut, &message);
  EXPECT_LT(n, kFrames) << message;
}

TEST_F(VideoSourceTest, CorruptedBytesMidStreamDoNotCrash) {
  const fs::path path = WriteTestVideo("clip.mp4");
  std::vector<char> bytes = ReadBytes(path);
  for (size_t i = bytes.size() / 3; i < bytes.size() / 3 + bytes.size() / 6; i += 7)
    bytes[i] = static_cast<char>(0xA5 ^ bytes[i]);
  const fs::path bad = dir_ / "corrupt.mp4";
  WriteBytes(bad, bytes);
  std::string message;
  const int n = ReadAllOrRefuse(bad, &message);
  EXPECT_LE(n, kFrames) << message;
}

TEST_F(VideoSourceTest, CorruptedMjpegAviSkipsOrEnds) {
  // An AVI of independent JPEG frames: damage in the middle hits single frames.
  const fs::path path = dir_ / "clip.avi";
  {
    cv::VideoWriter w(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                      30.0, cv::Size(kWidth, kHeight));
    if (!w.isOpened()) GTEST_SKIP() << "no MJPEG encoder in this OpenCV";
    for (int i = 0; i < kFrames; ++i) w.write(TestFrame(i));
  }
  std::vector<char> bytes = ReadBytes(path);
  for (size_t i = bytes.size() * 2 / 5; i < bytes.size() * 3 / 5; ++i) bytes[i] = 0;
  const fs::path bad = dir_ / "zeroed.avi";
  WriteBytes(bad, bytes);
  std::string message;
  const int n = ReadAllOrRefuse(bad, &message);
  EXPECT_LE(n, kFrames) << message;
}

TEST_F(VideoSourceTest, EmptyFileIsAnInputErrorNamingIt) {
  const fs::path path = dir_ / "empty.mp4";
  WriteBytes(path, {});
  try {
    VideoSource::Open(path);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("empty.mp4"), std::string::npos) << m;
    EXPECT_NE(m.find("empty"), std::string::npos) << m;
    EXPECT_NE(m.find("expected a video"), std::string::npos) << m;
  }
}

TEST_F(VideoSourceTest, TextFileNamedMp4IsAnInputErrorNamingIt) {
  const fs::path path = dir_ / "notes.mp4";
  std::ofstream(path) << "This is not a video, just some text pretending to be one.\n";
  try {
    VideoSource::Open(path);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("notes.mp4"), std::string::npos) << m;
    EXPECT_NE(m.find("expected a video"), std::string::npos) << m;
  }
}

TEST_F(VideoSourceTest, MissingPathIsAnInputErrorNamingIt) {
  const fs::path path = dir_ / "nowhere" / "clip.mp4";
  try {
    VideoSource::Open(path);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path.string()), std::string::npos) << m;
    EXPECT_NE(m.find("no such file"), std::string::npos) << m;
  }
}

TEST_F(VideoSourceTest, ImageFolderSortsByNumberRecordsGapsAndIgnoresStrays) {
  const fs::path folder = dir_ / "frames";
  fs::create_directory(folder);
  // Numbers 1, 2, 4, 10 (gaps 3 and 5..9); names sort differently as text.
  for (int i : {10, 2, 1, 4}) {
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%d.png", i);
    ASSERT_TRUE(cv::imwrite((folder / name).string(), TestFrame(i)));
  }
  std::ofstream(folder / "notes.txt") << "stray file\n";
  std::ofstream(folder / "cover.png") << "no number in the name\n";
  auto source = VideoSource::Open(folder);
  EXPECT_EQ(source->frame_count(), 4);
  EXPECT_EQ(source->width(), kWidth);
  std::vector<int> indices;
  VideoFrame frame;
  while (source->Next(&frame)) {
    indices.push_back(frame.index);
    // PNG is lossless.
    EXPECT_EQ(cv::norm(frame.image, TestFrame(frame.index), cv::NORM_INF), 0.0);
  }
  EXPECT_EQ(indices, (std::vector<int>{1, 2, 4, 10}));
  EXPECT_EQ(source->report().missing_numbers, (std::vector<int>{3, 5, 6, 7, 8, 9}));
  EXPECT_EQ(source->report().ignored_files, (std::vector<std::string>{"cover.png", "notes.txt"}));
  EXPECT_NE(source->report().BriefReport().find("notes.txt"), std::string::npos);
}

TEST_F(VideoSourceTest, ImageFolderSkipsUndecodableImages) {
  const fs::path folder = dir_ / "frames";
  fs::create_directory(folder);
  for (int i : {0, 1, 3}) cv::imwrite((folder / (std::to_string(i) + ".png")).string(), TestFrame(i));
  std::ofstream(folder / "2.png") << "garbage, not a PNG";
  auto source = VideoSource::Open(folder);
  std::vector<int> indices;
  VideoFrame frame;
  while (source->Next(&frame)) indices.push_back(frame.index);
  EXPECT_EQ(indices, (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(source->report().skipped_frames, (std::vector<int>{2}));
}

TEST_F(VideoSourceTest, ImageFolderFrameSizeChangeNamesFrameAndBothSizes) {
  const fs::path folder = dir_ / "frames";
  fs::create_directory(folder);
  cv::imwrite((folder / "img_001.png").string(), TestFrame(1));
  cv::imwrite((folder / "img_002.png").string(), TestFrame(2));
  cv::imwrite((folder / "img_003.png").string(), TestFrame(3, cv::Size(200, 100)));
  auto source = VideoSource::Open(folder);
  VideoFrame frame;
  ASSERT_TRUE(source->Next(&frame));
  ASSERT_TRUE(source->Next(&frame));
  try {
    source->Next(&frame);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("img_003.png"), std::string::npos) << m;
    EXPECT_NE(m.find("frame 3"), std::string::npos) << m;
    EXPECT_NE(m.find("200x100"), std::string::npos) << m;
    EXPECT_NE(m.find("160x120"), std::string::npos) << m;
  }
}

TEST_F(VideoSourceTest, FolderWithoutImagesAndDuplicateNumbersAreInputErrors) {
  const fs::path empty = dir_ / "empty";
  fs::create_directory(empty);
  std::ofstream(empty / "readme.txt") << "x";
  EXPECT_THROW(VideoSource::Open(empty), InputError);

  const fs::path dup = dir_ / "dup";
  fs::create_directory(dup);
  cv::imwrite((dup / "1.png").string(), TestFrame(1));
  cv::imwrite((dup / "001.jpg").string(), TestFrame(1));
  try {
    VideoSource::Open(dup);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("1.png"), std::string::npos) << m;
    EXPECT_NE(m.find("001.jpg"), std::string::npos) << m;
  }
}

TEST(VideoSourceOptionsTest, RejectsNonPositiveFailureLimit) {
  VideoSourceOptions o;
  EXPECT_TRUE(o.Check().empty());
  o.max_consecutive_failures = 0;
  EXPECT_FALSE(o.Check().empty());
}

}  // namespace
}  // namespace monocap
