// Writing output files whole or not at all.
//
// Conventions: the contents go to a temporary file in the same folder
// ("<name>.partial-<pid>"), flushed and closed, then renamed over the target,
// so a reader never sees a half-written file and a run stopped midway leaves
// no file that looks complete. Errors throw InputError naming the path.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace monocap {

void WriteFileAtomically(const std::filesystem::path& path, std::string_view contents);

// Reads a whole text file; InputError naming the path if it cannot be read.
std::string ReadTextFile(const std::filesystem::path& path);

}  // namespace monocap
