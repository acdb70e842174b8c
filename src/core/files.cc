#include "core/files.h"

#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "core/error.h"

namespace fs = std::filesystem;

namespace carbench::core {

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
  fs::rename(tmp, path);
}

}  // namespace carbench::core
