#include "monocap/io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <streambuf>
#include <system_error>
#include <vector>

#include "monocap/util/error.h"
#include "monocap/util/live_files.h"

namespace monocap {
namespace {

namespace fs = std::filesystem;

std::string ErrnoText(int error) { return std::strerror(error); }

// "<name>.partial-<pid>-<n>" beside `path`: unique per process and call, so
// that two writers (processes or threads) never share a temporary file.
fs::path TemporaryPathFor(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  return path.parent_path() /
         (path.filename().string() + ".partial-" + std::to_string(::getpid()) + "-" +
          std::to_string(counter.fetch_add(1)));
}

// Writes all of `contents` to `fd`; false with errno set on failure.
bool WriteAll(int fd, std::string_view contents) {
  const char* data = contents.data();
  size_t left = contents.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    left -= static_cast<size_t>(n);
  }
  return true;
}

// A stream buffer writing to a file descriptor through a fixed buffer. The
// first write error is kept (errno) and makes every later write fail, so the
// stream goes bad and the caller can report it.
class FdStreambuf : public std::streambuf {
 public:
  explicit FdStreambuf(int fd) : fd_(fd), buffer_(kBufferSize) {
    setp(buffer_.data(), buffer_.data() + buffer_.size());
  }
  int error() const { return error_; }
  // Writes out what is buffered; false on error.
  bool Flush() {
    const std::ptrdiff_t n = pptr() - pbase();
    if (n > 0 && error_ == 0 && !WriteAll(fd_, std::string_view(pbase(), static_cast<size_t>(n))))
      error_ = errno != 0 ? errno : EIO;
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    return error_ == 0;
  }

 protected:
  int_type overflow(int_type ch) override {
    if (!Flush()) return traits_type::eof();
    if (traits_type::eq_int_type(ch, traits_type::eof())) return traits_type::not_eof(ch);
    *pptr() = traits_type::to_char_type(ch);
    pbump(1);
    return ch;
  }
  std::streamsize xsputn(const char* data, std::streamsize n) override {
    if (error_ != 0) return 0;
    if (n <= epptr() - pptr()) {
      std::memcpy(pptr(), data, static_cast<size_t>(n));
      pbump(static_cast<int>(n));
      return n;
    }
    // Larger than the room left: flush, then write it directly.
    if (!Flush()) return 0;
    if (n < static_cast<std::streamsize>(buffer_.size())) {
      std::memcpy(pptr(), data, static_cast<size_t>(n));
      pbump(static_cast<int>(n));
      return n;
    }
    if (!WriteAll(fd_, std::string_view(data, static_cast<size_t>(n)))) {
      error_ = errno != 0 ? errno : EIO;
      return 0;
    }
    return n;
  }
  int sync() override { return Flush() ? 0 : -1; }

 private:
  static constexpr size_t kBufferSize = 1 << 16;
  int fd_;
  std::vector<char> buffer_;
  int error_ = 0;
};

}  // namespace

namespace {

// What `path` names once its symbolic links are followed hop by hop (also
// to a file or folder that does not exist yet; relative links from their
// folder). `what`: "cannot write" or the like, for the messages.
fs::path FollowLinks(const fs::path& path, const char* what) {
  std::error_code ec;
  fs::path target = path;
  for (int hops = 0; fs::is_symlink(fs::symlink_status(target, ec)); ++hops) {
    if (hops == 40) ThrowInputError(what, " ", path.string(), ": too many levels of symbolic links");
    const fs::path next = fs::read_symlink(target, ec);
    if (ec)
      ThrowInputError(what, " ", path.string(), ": its symbolic link cannot be read (",
                      ec.message(), ")");
    target = (next.is_absolute() ? next : target.parent_path() / next).lexically_normal();
  }
  return target;
}

}  // namespace

fs::path ResolveOutputFile(const fs::path& path) {
  if (path.empty() || !path.has_filename())
    ThrowInputError("cannot write \"", path.string(), "\": not a file name");
  std::error_code ec;
  // A symbolic link: the file it names is written (the link stays).
  const fs::path target = FollowLinks(path, "cannot write");
  const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(folder, ec))
    ThrowInputError("cannot write ", path.string(), ": folder ", folder.string(),
                    " does not exist");
  const fs::file_status status = fs::status(target, ec);
  if (fs::is_directory(status)) ThrowInputError("cannot write ", path.string(), ": it is a folder");
  // A device, pipe or socket would be replaced by a plain file (the atomic
  // rename), /dev/full or a FIFO among them: refused.
  if (fs::exists(status) && !fs::is_regular_file(status))
    ThrowInputError("cannot write ", path.string(),
                    ": it is not a regular file (a device, pipe or socket); expected a file name "
                    "to create or replace");
  return target;
}

namespace {

// Creates a temporary file beside `path`, lets `fill(fd)` write it (it
// returns 0 or an errno), fsyncs, closes and renames it over `path`. On any
// failure, or if `fill` throws, the temporary file is removed.
template <typename Fill>
void WriteThroughTemporary(const fs::path& named, Fill&& fill) {
  const fs::path& path = named;
  const fs::path target = ResolveOutputFile(named);
  const fs::path temporary = TemporaryPathFor(target);
  const LiveFile live(temporary);  // removed if a signal ends the run
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) ThrowInputError("cannot write ", path.string(), ": ", ErrnoText(errno));
  std::error_code ec;
  int error = 0;
  try {
    error = fill(fd);
  } catch (...) {
    ::close(fd);
    fs::remove(temporary, ec);
    throw;
  }
  bool ok = error == 0 && ::fsync(fd) == 0;
  if (!ok && error == 0) error = errno;
  if (::close(fd) != 0 && ok) {
    ok = false;
    error = errno;
  }
  if (!ok) {
    fs::remove(temporary, ec);
    ThrowInputError("cannot write ", path.string(), ": ", ErrnoText(error));
  }
  fs::rename(temporary, target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    ThrowInputError("cannot write ", path.string(), ": renaming ", temporary.string(),
                    " over it failed: ", ec.message());
  }
}

}  // namespace

void WriteFileAtomically(const fs::path& path, std::string_view contents) {
  WriteThroughTemporary(path, [&](int fd) { return WriteAll(fd, contents) ? 0 : errno; });
}

void WriteFileAtomically(const fs::path& path,
                         const std::function<void(std::ostream&)>& writer) {
  WriteThroughTemporary(path, [&](int fd) {
    FdStreambuf buffer(fd);
    std::ostream out(&buffer);
    writer(out);
    out.flush();
    if (buffer.error() != 0) return buffer.error();
    if (!out) return EIO;  // the writer left the stream bad
    return buffer.Flush() ? 0 : buffer.error();
  });
}

fs::path TemporaryPathBeside(const fs::path& path) { return TemporaryPathFor(path); }

void MakeOutputFolder(const fs::path& folder) {
  std::error_code ec;
  // A dangling link's folder is made where it points ("File exists" before).
  const fs::path target = FollowLinks(folder, "cannot create the output folder");
  // The folders this creates, outermost first: every prefix of the path
  // that does not exist yet, as the system resolves it (through links and
  // "..": "kept/q/r/.." makes kept/q/r too). A run that fails, or that a
  // signal ends, before anything is written in them removes them again.
  std::vector<fs::path> missing;
  fs::path prefix;
  for (const fs::path& part : fs::absolute(target, ec)) {
    prefix /= part;
    if (part.empty() || part == "." || part == "..") continue;
    if (!fs::exists(prefix, ec)) missing.push_back(prefix);
  }
  fs::create_directories(target, ec);
  if (ec || !fs::is_directory(folder))
    ThrowInputError(folder.string(), ": cannot create the output folder: ", ec.message());
  for (const fs::path& p : missing) RemoveFolderIfLeftEmpty(p);
}

std::ifstream OpenFileForReading(const fs::path& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  // A symlink loop or a folder without permission is not "no such file".
  if (ec && ec != std::errc::no_such_file_or_directory)
    ThrowInputError("cannot read ", path.string(), ": ", ec.message());
  if (!fs::exists(status))
    ThrowInputError("cannot read ", path.string(), ": no such file");
  if (fs::is_directory(status))
    ThrowInputError("cannot read ", path.string(), ": it is a folder, expected a file");
  // A device or a pipe (/dev/zero, a FIFO) never ends or blocks: inputs are
  // files on disk.
  if (!fs::is_regular_file(status))
    ThrowInputError("cannot read ", path.string(),
                    ": not a regular file (a device, pipe or socket); expected a file on disk");
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError("cannot read ", path.string(), ": ", ErrnoText(errno));
  return in;
}

std::string ReadTextFile(const fs::path& path) {
  std::ifstream in = OpenFileForReading(path);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) ThrowInputError("cannot read ", path.string(), ": read error");
  return text.str();
}

}  // namespace monocap
