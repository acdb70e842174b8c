// "KEY=VALUE" as `--set` and a sweep's or a tune's overrides write it.
#pragma once

#include <string>
#include <string_view>
#include <utility>

#include <nlohmann/json.hpp>

namespace carbench::core {

// The key and the value of KEY=VALUE: VALUE as JSON when it parses as JSON (0.12, true, [1, 2],
// "text"), else the text itself as a string (so --set world.file=office needs no quotes).
// Throws ConfigError without a '=' or with an empty key.
std::pair<std::string, nlohmann::json> parseAssignment(std::string_view assignment);

}  // namespace carbench::core
