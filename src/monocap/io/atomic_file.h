// Writing output files whole or not at all.
//
// Conventions: the contents go to a temporary file in the same folder
// ("<name>.partial-<pid>-<n>", n counting calls within the process), written,
// fsync'ed and closed, then renamed over the target (std::filesystem::rename),
// so a reader never sees a half-written file and a run stopped midway leaves
// no file that looks complete (at worst a "*.partial-*" file). The folder
// must exist (it is not created). Errors throw InputError naming the path;
// the temporary file is removed on failure.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace monocap {

void WriteFileAtomically(const std::filesystem::path& path, std::string_view contents);

// Reads a whole text file; InputError naming the path if it cannot be read.
std::string ReadTextFile(const std::filesystem::path& path);

}  // namespace monocap
