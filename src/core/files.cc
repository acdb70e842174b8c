#include "core/files.h"

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "core/error.h"

namespace fs = std::filesystem;

namespace carbench::core {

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
