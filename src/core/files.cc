#include "core/files.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "core/error.h"
#include "core/process.h"

namespace fs = std::filesystem;

namespace carbench::core {
namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The text of `file` decompressed by `tool -dc`; stops reading early once it has more than
// `max_lines` lines (> 0).
std::string readDecompressed(const std::string& file, const std::string& what, const std::string& tool, int max_lines) {
  if (!std::ifstream(file)) throw ConfigError(fmt::format("{}: cannot open the {}", file, what));
  const std::string cmd = fmt::format("{} -dc {}", tool, shellQuote(file));
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) throw ConfigError(fmt::format("{}: cannot run {} to decompress it", file, tool));
  std::string text;
  char buf[1 << 16];
  std::size_t got;
  long newlines = 0;
  bool enough = false;
  while (!enough && (got = std::fread(buf, 1, sizeof buf, pipe)) > 0) {
    text.append(buf, got);
    newlines += std::count(buf, buf + got, '\n');
    enough = max_lines > 0 && newlines > max_lines;
  }
  const int status = pclose(pipe);
  if (status != 0 && !enough) {
    throw ConfigError(fmt::format("{}:{}: {} cannot decompress past this line (the file is truncated or corrupt)", file,
                                  newlines + 1, tool));
  }
  return text;
}

}  // namespace

std::string readTextFile(const std::string& file, const std::string& what, int max_lines) {
  if (endsWith(file, ".xz")) return readDecompressed(file, what, "xz", max_lines);
  if (endsWith(file, ".gz")) return readDecompressed(file, what, "gzip", max_lines);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(fmt::format("{}: cannot open the {}", file, what));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool isFile(const std::string& path) noexcept {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

bool isFolder(const std::string& path) noexcept {
  std::error_code ec;
  return fs::is_directory(path, ec);
}

bool pathExists(const std::string& path) noexcept {
  std::error_code ec;
  return fs::exists(path, ec);
}

void writeFileAtomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw core::ConfigError(fmt::format("{}: cannot write", path));
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw core::ConfigError(fmt::format("{}: write failed", path));
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw core::ConfigError(fmt::format("{}: cannot write: {}", path, ec.message()));
  }
}

std::string folderNameProblem(const std::string& name) {
  if (name.empty()) return "is empty";
  if (name == "." || name == "..") return "is a relative folder, not a name";
  if (name.size() > kMaxFolderName) return fmt::format("is {} bytes long (at most {})", name.size(), kMaxFolderName);
  const bool ok = std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
  });
  return ok ? "" : "may hold only letters, digits, '_', '-' and '.' (it names an output file or folder)";
}

void createFolder(const std::string& path, const std::string& what) {
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec || !fs::is_directory(path, ec)) {
    throw core::ConfigError(fmt::format("{} {}: cannot create the folder{}", what, path, ec ? ": " + ec.message() : ""));
  }
}

}  // namespace carbench::core
