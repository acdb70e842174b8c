#include "sim/lidar.h"

#include <array>
#include <cmath>
#include <limits>

#include "core/angles.h"
#include "sim/mujoco_util.h"
#include "sim/world_geoms.h"

namespace carbench::sim {
namespace {
// Every geom group except the car's.
constexpr std::array<mjtByte, mjNGROUP> kWorldGroups = [] {
  std::array<mjtByte, mjNGROUP> groups{};
  groups.fill(1);
  groups[kCarGeomGroup] = 0;
  return groups;
}();
}  // namespace

LidarSensor::LidarSensor(const LidarParams& params, const mjModel* m, std::uint64_t seed, RayCulling culling)
    : params_(params),
      rng_(seed, "lidar"),
      site_id_(requireId(m, mjOBJ_SITE, "lidar", "lidar")),
      car_body_id_(requireId(m, mjOBJ_BODY, "base_link", "lidar")),
      scan_time_(1.0 / params.timing.rate_hz),
      schedule_(params.timing.schedule()),
      caster_(m, kWorldGroups.data(), car_body_id_, culling) {
  const auto empty = emptyScan(0.0);
  beam_cos_.resize(params_.beams);
  beam_sin_.resize(params_.beams);
  for (int i = 0; i < params_.beams; ++i) {
    const double a = empty.angle_min + i * empty.angle_increment;
    beam_cos_[i] = std::cos(a);
    beam_sin_[i] = std::sin(a);
  }
}

core::LaserScan LidarSensor::emptyScan(double stamp) const {
  core::LaserScan scan;
  scan.stamp = stamp;
  const bool full_circle = params_.fov_rad > 2 * core::kPi - 1e-9;
  // A full circle does not repeat its first beam; a partial fan includes both ends.
  scan.angle_increment = full_circle ? params_.fov_rad / params_.beams
                                     : params_.fov_rad / std::max(1, params_.beams - 1);
  scan.angle_min = full_circle ? -core::kPi : -params_.fov_rad / 2;
  scan.angle_max = scan.angle_min + (params_.beams - 1) * scan.angle_increment;
  scan.scan_time = scan_time_;
  scan.time_increment = scan_time_ / params_.beams;
  scan.range_min = params_.range_min_m;
  scan.range_max = params_.range_max_m;
  scan.ranges.assign(params_.beams, std::numeric_limits<float>::quiet_NaN());
  return scan;
}

float LidarSensor::castBeam(const mjModel* m, const mjData* d, int beam) {
  const mjtNum* origin = d->site_xpos + 3 * site_id_;
  const mjtNum* R = d->site_xmat + 9 * site_id_;
  const double c = beam_cos_[beam], s = beam_sin_[beam];
  const mjtNum dir[3] = {R[0] * c + R[1] * s, R[3] * c + R[4] * s, R[6] * c + R[7] * s};
  int geom = -1;
  const double dist = caster_.cast(m, d, origin, dir, &geom);
  // Draw both random numbers for every beam so that one beam's outcome never shifts the
  // noise of the next.
  const double noise = rng_.normal() * params_.noise_std_m;
  const bool dropped = rng_.bernoulli(params_.dropout_prob);
  if (dropped) return std::numeric_limits<float>::quiet_NaN();
  if (geom < 0 || dist < 0.0 || dist > params_.range_max_m) return std::numeric_limits<float>::infinity();
  if (dist < params_.range_min_m) return -std::numeric_limits<float>::infinity();
  return static_cast<float>(std::max(0.0, dist + noise));
}

std::optional<core::LaserScan> LidarSensor::step(const mjModel* m, const mjData* d, core::Nanos now, core::Nanos dt) {
  // Scans may run back to back, so one step can finish a scan and start the next.
  std::optional<core::LaserScan> done;
  const double beam_ns = scan_time_ * 1e9 / params_.beams;
  while (true) {
    if (!current_) {
      if (schedule_.nextTime() >= now + dt) break;
      current_start_ = schedule_.nextTime();
      schedule_.advance();
      current_ = emptyScan(core::toSeconds(current_start_));
      next_beam_ = 0;
    }
    while (next_beam_ < params_.beams) {
      const core::Nanos t_beam = current_start_ + static_cast<core::Nanos>(std::llround(next_beam_ * beam_ns));
      if (t_beam >= now + dt) break;
      current_->ranges[next_beam_] = castBeam(m, d, next_beam_);
      ++next_beam_;
    }
    if (next_beam_ < params_.beams) break;
    done.swap(current_);
    current_.reset();
  }
  return done;
}

core::LaserScan LidarSensor::scanNow(const mjModel* m, const mjData* d, double stamp) {
  core::LaserScan scan = emptyScan(stamp);
  for (int i = 0; i < params_.beams; ++i) scan.ranges[i] = castBeam(m, d, i);
  return scan;
}

}  // namespace carbench::sim
