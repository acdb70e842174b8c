// Seeded random streams. Every noise source owns a stream derived from (run seed, stream
// name), so adding a sensor never changes the noise another sensor sees, and a run is a pure
// function of its seed. The generator (xoshiro256**) and the normal transform are written out
// here rather than taken from <random>, whose distributions differ between standard libraries.
#pragma once

#include <cstdint>
#include <string_view>

namespace carbench::core {

class RandomStream {
 public:
  RandomStream(std::uint64_t seed, std::string_view stream_name);

  std::uint64_t nextU64();
  // Uniform in [0, 1).
  double uniform();
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Standard normal (Box-Muller, both outputs used).
  double normal();
  double normal(double mean, double sigma) { return mean + sigma * normal(); }
  bool bernoulli(double p) { return p > 0.0 && uniform() < p; }

 private:
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// FNV-1a hash of a name: stable across platforms and builds.
std::uint64_t hashName(std::string_view name);

}  // namespace carbench::core
