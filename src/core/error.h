// Typed errors at module boundaries. The command line turns ConfigError into exit code 2;
// the runner turns SimulationError into a failed run with a reason.
#pragma once

#include <stdexcept>
#include <string>

namespace carbench::core {

// Bad input: a missing or malformed file, an unknown key, a wrong type or an out-of-range
// value. The message names the file and the key.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The simulation itself went wrong (instability, NaN, the car left the world).
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace carbench::core
