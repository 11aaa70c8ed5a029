// Writing output files whole or not at all.
//
// Conventions: the contents go to a temporary file in the same folder
// ("<name>.partial-<pid>-<n>", n counting calls within the process), written,
// fsync'ed and closed, then renamed over the target (std::filesystem::rename),
// so a reader never sees a half-written file and a run stopped midway leaves
// no file that looks complete (a signal's handler removes the temporary
// file, util/live_files.h; after SIGKILL a "*.partial-*" file is left). The folder
// must exist (it is not created). Errors throw InputError naming the path;
// the temporary file is removed on failure.
#pragma once

#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace monocap {

void WriteFileAtomically(const std::filesystem::path& path, std::string_view contents);

// Streaming form: `writer` writes the contents to the stream it is given
// (buffered, straight into the temporary file), so that a large output is
// never held in memory whole. The file appears (renamed over `path`) only if
// `writer` returns normally and every byte was written; if `writer` throws,
// the temporary file is removed and the exception propagates unchanged. A
// write error (disk full, ...) is InputError naming the path, as above.
void WriteFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& writer);

// Creates `folder` and its parents (an output folder) or throws InputError
// naming it and saying why.
void MakeOutputFolder(const std::filesystem::path& folder);

// The file an output path names: itself, or the file a symbolic link
// names; InputError naming `path` when it is no file name, its folder does
// not exist, or it is a folder, a device, a pipe or a socket (which the
// atomic rename would replace by a plain file).
std::filesystem::path ResolveOutputFile(const std::filesystem::path& path);

// A fresh temporary path beside `path`: "<name>.partial-<pid>-<n>".
std::filesystem::path TemporaryPathBeside(const std::filesystem::path& path);

// Reads a whole text file; InputError naming the path if it cannot be read.
std::string ReadTextFile(const std::filesystem::path& path);
// Opens a file to read (binary) with ReadTextFile's checks and messages.
std::ifstream OpenFileForReading(const std::filesystem::path& path);

}  // namespace monocap
