// 2D scanning lidar, ray-cast with mj_ray's answer (found through the static-world grid of
// sim/ray_caster.h, identical to plain mj_ray bit for bit). Each beam is cast at its own time
// within the scan period (to the resolution of the physics step), so a turning car sees a
// distorted scan as a real spinning lidar does. The car's own geoms (kCarGeomGroup,
// sim/world_geoms.h) are never hit.
#pragma once

#include <optional>

#include <mujoco/mujoco.h>

#include "core/messages.h"
#include "core/random.h"
#include "core/time.h"
#include "sim/car_params.h"
#include "sim/ray_caster.h"
#include "sim/sensor_timing.h"

namespace carbench::sim {

struct LidarParams {
  SensorTiming timing{true, 10.0, 0.0, 0.005};
  MountParams mount = SensorMounts{}.lidar;
  int beams = 360;
  double fov_rad = 6.283185307179586;
  double range_min_m = 0.15;
  double range_max_m = 12.0;
  double noise_std_m = 0.01;
  double dropout_prob = 0.0;

  template <class V>
  void visit(V& v) {
    timing.visit(v);
    v.section("mount", mount);
    v.integer("beams", beams, {.unit = "", .min = 1, .max = 10000, .doc = "beams per scan"});
    v.num("fov_rad", fov_rad, {.unit = "rad", .min = 0.01, .max = 6.283185307179586, .doc = "field of view, centred on the laser x axis"});
    v.num("range_min_m", range_min_m, {.unit = "m", .min = 0.0, .max = 10, .doc = "closer returns are reported as -inf"});
    v.num("range_max_m", range_max_m, {.unit = "m", .min = 0.1, .max = 200, .doc = "no return within this is reported as +inf"});
    v.num("noise_std_m", noise_std_m, {.unit = "m", .min = 0.0, .max = 1.0, .doc = "Gaussian range noise"});
    v.num("dropout_prob", dropout_prob, {.unit = "", .min = 0.0, .max = 1.0, .doc = "probability that a beam returns nothing (NaN)"});
  }
};

class LidarSensor {
 public:
  // `culling` kNone casts every beam with plain mj_ray (tests compare the two).
  LidarSensor(const LidarParams& params, const mjModel* m, std::uint64_t seed,
              RayCulling culling = RayCulling::kGrid);

  // Casts the beams whose time falls in [now, now + dt) on the state in `d` (which is the
  // state at `now`). Returns the scan once its last beam has been cast.
  std::optional<core::LaserScan> step(const mjModel* m, const mjData* d, core::Nanos now, core::Nanos dt);
  // Casts all beams at one instant (benchmarks and tests of geometry).
  core::LaserScan scanNow(const mjModel* m, const mjData* d, double stamp);
  // Latency counted from the scan's stamp (its first beam) to delivery.
  double deliveryDelay() const { return scan_time_ + params_.timing.latency_s; }

 private:
  core::LaserScan emptyScan(double stamp) const;
  float castBeam(const mjModel* m, const mjData* d, int beam);

  LidarParams params_;
  core::RandomStream rng_;
  int site_id_;
  int car_body_id_;
  double scan_time_;
  core::PeriodicSchedule schedule_;
  std::optional<core::LaserScan> current_;
  core::Nanos current_start_ = 0;
  int next_beam_ = 0;
  std::vector<double> beam_cos_, beam_sin_;
  RayCaster caster_;
};

}  // namespace carbench::sim
