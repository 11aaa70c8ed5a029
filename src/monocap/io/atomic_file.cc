#include "monocap/io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "monocap/util/error.h"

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

}  // namespace

void WriteFileAtomically(const fs::path& path, std::string_view contents) {
  if (path.empty() || !path.has_filename())
    ThrowInputError("cannot write \"", path.string(), "\": not a file name");
  std::error_code ec;
  const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (!fs::is_directory(folder, ec))
    ThrowInputError("cannot write ", path.string(), ": folder ", folder.string(),
                    " does not exist");
  if (fs::is_directory(path, ec))
    ThrowInputError("cannot write ", path.string(), ": it is a folder");

  const fs::path temporary = TemporaryPathFor(path);
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) ThrowInputError("cannot write ", path.string(), ": ", ErrnoText(errno));
  bool ok = WriteAll(fd, contents) && ::fsync(fd) == 0;
  int error = ok ? 0 : errno;
  if (::close(fd) != 0 && ok) {
    ok = false;
    error = errno;
  }
  if (!ok) {
    fs::remove(temporary, ec);
    ThrowInputError("cannot write ", path.string(), ": ", ErrnoText(error));
  }
  fs::rename(temporary, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    ThrowInputError("cannot write ", path.string(), ": renaming ", temporary.string(),
                    " over it failed: ", ec.message());
  }
}

std::string ReadTextFile(const fs::path& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status))
    ThrowInputError("cannot read ", path.string(), ": no such file");
  if (fs::is_directory(status))
    ThrowInputError("cannot read ", path.string(), ": it is a folder, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError("cannot read ", path.string(), ": ", ErrnoText(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) ThrowInputError("cannot read ", path.string(), ": read error");
  return text.str();
}

}  // namespace monocap
