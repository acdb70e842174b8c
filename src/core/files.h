// Writing result files so that an interrupted run never leaves a half file under the final name.
#pragma once

#include <string>

namespace carbench::core {

// Writes `text` to path + ".tmp" and renames it over `path`. Throws core::ConfigError naming
// the path when it cannot be written (and removes the temporary file).
void writeFileAtomic(const std::string& path, const std::string& text);

}  // namespace carbench::core
