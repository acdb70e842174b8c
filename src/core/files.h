// Writing result files so that an interrupted run never leaves a half file under the final name.
#pragma once

#include <string>

namespace carbench::core {

// Writes `text` to path + ".tmp" and renames it over `path`. Throws core::ConfigError naming
// the path when it cannot be written (and removes the temporary file).
void writeFileAtomic(const std::string& path, const std::string& text);

// Creates the folder `path` and its parents. Throws core::ConfigError "WHAT PATH: cannot create
// the folder: REASON" (an existing file in the way, no permission, /proc, a name too long).
void createFolder(const std::string& path, const std::string& what = "--out");

// Whether `path` is an existing regular file / folder / anything. A name the file system refuses
// (longer than it allows, a symlink loop, no permission) is "no", never an exception: paths come
// from input files.
bool isFile(const std::string& path) noexcept;
bool isFolder(const std::string& path) noexcept;
bool pathExists(const std::string& path) noexcept;

// The text of `file`; a name ending in .xz or .gz is decompressed through `xz -dc` / `gzip -dc`
// (xz-utils, gzip). With max_lines > 0 a compressed file is read only until it has more than
// max_lines lines (the start of a large log). Throws core::ConfigError "FILE: cannot open the
// WHAT", or "FILE:LINE: xz cannot decompress past this line (...)" for a truncated or corrupt
// file: what came out before the damage must not pass as a shorter file.
std::string readTextFile(const std::string& file, const std::string& what, int max_lines = 0);

// A name that becomes one path component (a scenario, suite or sweep name names its output
// folder): letters, digits, '_', '-', '.', at most kMaxFolderName bytes, not "." or "..".
// Returns "" when valid, else what is wrong with it.
inline constexpr std::size_t kMaxFolderName = 128;
std::string folderNameProblem(const std::string& name);

}  // namespace carbench::core
