// Test helper: evo's APE without alignment between two TUM files (evo_ape tum REF EST, no -a):
// the poses associated by their time stamp, the RMS of the full 3D translation difference, here
// over the stamps in [start, end] (the scored window).
#pragma once

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <Eigen/Core>

namespace carbench::test_support {

// Positions by time stamp in microseconds (TUM files carry 9 decimals; evo associates within 10 ms).
inline std::map<long long, Eigen::Vector3d> readTumPositions(const std::string& file) {
  std::map<long long, Eigen::Vector3d> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double t, x, y, z;
    if (ss >> t >> x >> y >> z) out[std::llround(t * 1e6)] = Eigen::Vector3d(x, y, z);
  }
  return out;
}

struct Ape {
  double rmse = 0.0;
  std::size_t pairs = 0;
  double max_abs_z = 0.0;  // of either file's associated poses
};

inline Ape apeWithoutAlignment(const std::string& reference, const std::string& estimate, double start, double end) {
  const auto ref = readTumPositions(reference);
  const auto est = readTumPositions(estimate);
  Ape a;
  double ss = 0.0;
  for (const auto& [us, p] : ref) {
    const double t = static_cast<double>(us) * 1e-6;
    if (t < start - 1e-6 || t > end + 1e-6) continue;
    const auto it = est.find(us);
    if (it == est.end()) continue;
    ss += (it->second - p).squaredNorm();
    a.max_abs_z = std::max({a.max_abs_z, std::abs(p.z()), std::abs(it->second.z())});
    ++a.pairs;
  }
  a.rmse = a.pairs > 0 ? std::sqrt(ss / static_cast<double>(a.pairs)) : 0.0;
  return a;
}

}  // namespace carbench::test_support
