// `carbench validate`: one file checked as the command that reads it would check it.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace carbench::batch {

// A sweep or league is validated case by case up to this many distinct configurations (building
// a stack costs tens of milliseconds; the rest are parsed and expanded, not built).
inline constexpr std::size_t kMaxBuiltCases = 100;

// Reads `file` — a scenario, suite, league (a suite with a grid or seeds), sweep or gate file, told
// apart by the keys only that kind accepts — applies `sets` (key=value; not for gate files) and
// builds the world and the stack of every scenario it names (scenario::checkRunnable), so a broken
// world XML, URDF or map fails here as it would fail the run. Returns what the file is
// ("suite of 3", "sweep of 40 cases"); throws core::ConfigError naming the file and the key.
std::string validateFile(const std::string& file, const std::vector<std::string>& sets);

}  // namespace carbench::batch
