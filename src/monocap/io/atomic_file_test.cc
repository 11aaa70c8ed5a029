#include "monocap/io/atomic_file.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "monocap/util/error.h"
#include "test_support.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;

template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("<not an InputError: ") + e.what() + ">";
  }
  return "<no exception>";
}

// Names of the files in `dir`.
std::vector<std::string> Listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("monocap-atomic-file"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(AtomicFileTest, WritesAndReadsBack) {
  const fs::path path = dir_ / "out.txt";
  WriteFileAtomically(path, "hello\nworld\n");
  EXPECT_EQ(ReadTextFile(path), "hello\nworld\n");
  EXPECT_EQ(Listing(dir_), std::vector<std::string>{"out.txt"}) << "no temporary file left";
}

TEST_F(AtomicFileTest, OverwritesAndKeepsBinaryContents) {
  const fs::path path = dir_ / "data.bin";
  WriteFileAtomically(path, std::string(10000, 'x'));
  const std::string binary("a\0b\r\n\xff", 6);
  WriteFileAtomically(path, binary);
  EXPECT_EQ(ReadTextFile(path), binary);
  WriteFileAtomically(path, "");
  EXPECT_EQ(ReadTextFile(path), "");
  EXPECT_EQ(fs::file_size(path), 0u);
  EXPECT_EQ(Listing(dir_), std::vector<std::string>{"data.bin"});
}

TEST_F(AtomicFileTest, RelativePathInCurrentFolder) {
  const fs::path old = fs::current_path();
  fs::current_path(dir_);
  WriteFileAtomically("relative.txt", "r");
  fs::current_path(old);
  EXPECT_EQ(ReadTextFile(dir_ / "relative.txt"), "r");
}

TEST_F(AtomicFileTest, ErrorMissingFolderNamesPathAndLeavesNothing) {
  const fs::path path = dir_ / "no_such_folder" / "out.json";
  EXPECT_THAT(ErrorOf([&] { WriteFileAtomically(path, "x"); }),
              AllOf(HasSubstr(path.string()), HasSubstr("does not exist")));
  EXPECT_TRUE(Listing(dir_).empty());
}

TEST_F(AtomicFileTest, ErrorTargetIsAFolder) {
  const fs::path path = dir_ / "folder";
  fs::create_directory(path);
  EXPECT_THAT(ErrorOf([&] { WriteFileAtomically(path, "x"); }),
              AllOf(HasSubstr(path.string()), HasSubstr("is a folder")));
  EXPECT_EQ(Listing(dir_), std::vector<std::string>{"folder"});
}

TEST_F(AtomicFileTest, ErrorReadMissingOrFolder) {
  EXPECT_THAT(ErrorOf([&] { ReadTextFile(dir_ / "missing.txt"); }),
              AllOf(HasSubstr("missing.txt"), HasSubstr("no such file")));
  EXPECT_THAT(ErrorOf([&] { ReadTextFile(dir_); }),
              AllOf(HasSubstr(dir_.string()), HasSubstr("folder")));
}

TEST_F(AtomicFileTest, ConcurrentWritersNeverInterleave) {
  const fs::path path = dir_ / "shared.txt";
  std::vector<std::string> contents;
  for (int t = 0; t < 4; ++t) contents.push_back(std::string(200000, static_cast<char>('a' + t)));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 5; ++i) WriteFileAtomically(path, contents[t]);
    });
  for (auto& thread : threads) thread.join();
  const std::string final_contents = ReadTextFile(path);
  EXPECT_NE(std::find(contents.begin(), contents.end(), final_contents), contents.end())
      << "the file is not one writer's whole contents (" << final_contents.size() << " bytes)";
  EXPECT_EQ(Listing(dir_), std::vector<std::string>{"shared.txt"});
}

// The streaming form (a writer callback).

TEST_F(AtomicFileTest, StreamingWriterWritesAndReadsBack) {
  const fs::path path = dir_ / "streamed.txt";
  // More than the writer's buffer, in pieces of every size, so that the
  // buffered, flushed and direct paths are all taken.
  std::string expected;
  WriteFileAtomically(path, [&](std::ostream& out) {
    for (int i = 0; i < 2000; ++i) {
      const std::string piece(static_cast<size_t>(i * 37 % 300), static_cast<char>('a' + i % 26));
      out << piece << i << '\n';
      expected += piece + std::to_string(i) + "\n";
    }
    const std::string big(200000, 'z');
    out.write(big.data(), static_cast<std::streamsize>(big.size()));
    expected += big;
    out.put('!');
    expected += '!';
  });
  EXPECT_EQ(ReadTextFile(path), expected);
  EXPECT_EQ(Listing(dir_), std::vector<std::string>{"streamed.txt"}) << "no temporary file left";
}

TEST_F(AtomicFileTest, StreamingWriterEmptyAndOverwrite) {
  const fs::path path = dir_ / "out.txt";
  WriteFileAtomically(path, "old contents");
  WriteFileAtomically(path, [](std::ostream&) {});
  EXPECT_EQ(ReadTextFile(path), "");
  WriteFileAtomically(path, [](std::ostream& out) { out << "new"; });
  EXPECT_EQ(ReadTextFile(path), "new");
  EXPECT_EQ(Listing(dir_), std::vector<std::string>{"out.txt"});
}

TEST_F(AtomicFileTest, StreamingWriterThrowingLeavesNoFileAndNoTemporary) {
  const fs::path path = dir_ / "poses.json";
  struct WriterFailed : std::runtime_error {
    using std::runtime_error::runtime_error;
  };
  EXPECT_THROW(WriteFileAtomically(path,
                                   [](std::ostream& out) {
                                     out << std::string(300000, 'x');  // some of it on disk
                                     throw WriterFailed("stop");
                                   }),
               WriterFailed);
  EXPECT_TRUE(Listing(dir_).empty()) << "neither the file nor a temporary";
  // An InputError from the writer comes through unchanged, too.
  EXPECT_EQ(ErrorOf([&] {
              WriteFileAtomically(path, [](std::ostream&) { ThrowInputError("frame 7: bad"); });
            }),
            "frame 7: bad");
  EXPECT_TRUE(Listing(dir_).empty());
}

TEST_F(AtomicFileTest, StreamingWriterThrowingKeepsThePreviousFile) {
  const fs::path path = dir_ / "out.txt";
  WriteFileAtomically(path, "complete");
  EXPECT_ANY_THROW(WriteFileAtomically(path, [](std::ostream& out) {
    out << "half";
    throw std::runtime_error("stop");
  }));
  EXPECT_EQ(ReadTextFile(path), "complete");
  EXPECT_EQ(Listing(dir_), std::vector<std::string>{"out.txt"});
}

TEST_F(AtomicFileTest, StreamingWriterBadStreamIsAnErrorNamingThePath) {
  const fs::path path = dir_ / "out.txt";
  EXPECT_THAT(ErrorOf([&] {
                WriteFileAtomically(path, [](std::ostream& out) {
                  out << "x";
                  out.setstate(std::ios::badbit);
                });
              }),
              AllOf(HasSubstr("cannot write"), HasSubstr(path.string())));
  EXPECT_TRUE(Listing(dir_).empty());
}

TEST_F(AtomicFileTest, StreamingWriterMissingFolderNamesPath) {
  const fs::path path = dir_ / "no_such_folder" / "out.json";
  bool called = false;
  EXPECT_THAT(ErrorOf([&] { WriteFileAtomically(path, [&](std::ostream&) { called = true; }); }),
              AllOf(HasSubstr(path.string()), HasSubstr("does not exist")));
  EXPECT_FALSE(called);
  EXPECT_TRUE(Listing(dir_).empty());
}

}  // namespace
}  // namespace monocap
