// AMCL: Monte Carlo localization on a known occupancy grid (the world's ground-truth map or a
// SLAM map). Odometry motion model (Thrun et al., Probabilistic Robotics 5.4, alpha1..4),
// likelihood-field sensor model (distance to the nearest occupied cell, z_hit Gaussian plus
// z_rand), KLD-adaptive particle count between min and max (Fox 2003), low-variance
// resampling when the effective sample size drops below a fraction of the particle count.
// Deterministic: all randomness comes from one seeded core::RandomStream.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/messages.h"
#include "core/occupancy_grid.h"
#include "core/random.h"

namespace carbench::slam {

struct AmclParams {
  int min_particles = 200;
  int max_particles = 3000;
  double kld_err = 0.05;
  double kld_z = 2.326;  // upper standard normal quantile (0.99)
  double bin_xy_m = 0.2;
  double bin_yaw_rad = 0.2;
  double alpha1 = 0.1;  // rotation noise from rotation
  double alpha2 = 0.1;  // rotation noise from translation
  double alpha3 = 0.1;  // translation noise from translation
  double alpha4 = 0.1;  // translation noise from rotation
  double z_hit = 0.95;
  double z_rand = 0.05;
  double sigma_hit_m = 0.1;
  double max_range_m = 12.0;
  int max_beams = 60;
  double beam_weight = 0.3;   // exponent on each beam's likelihood (beams are not independent)
  double update_min_d_m = 0.05;
  double update_min_a_rad = 0.05;
  double resample_ess_ratio = 0.5;
  double init_sigma_xy_m = 0.5;
  double init_sigma_yaw_rad = 0.2;
  template <class V>
  void visit(V& v) {
    v.integer("min_particles", min_particles, {.unit = "", .min = 10, .max = 1000000, .doc = "KLD lower bound"});
    v.integer("max_particles", max_particles, {.unit = "", .min = 10, .max = 1000000, .doc = "KLD upper bound"});
    v.num("kld_err", kld_err, {.unit = "", .min = 1e-4, .max = 1.0, .doc = "KLD error bound"});
    v.num("kld_z", kld_z, {.unit = "", .min = 0.0, .max = 10.0, .doc = "KLD normal quantile"});
    v.num("bin_xy_m", bin_xy_m, {.unit = "m", .min = 0.01, .max = 10.0, .doc = "KLD histogram bin, position"});
    v.num("bin_yaw_rad", bin_yaw_rad, {.unit = "rad", .min = 0.01, .max = 3.2, .doc = "KLD histogram bin, yaw"});
    v.num("alpha1", alpha1, {.unit = "", .min = 0.0, .max = 10.0, .doc = "rotation noise from rotation"});
    v.num("alpha2", alpha2, {.unit = "", .min = 0.0, .max = 10.0, .doc = "rotation noise from translation"});
    v.num("alpha3", alpha3, {.unit = "", .min = 0.0, .max = 10.0, .doc = "translation noise from translation"});
    v.num("alpha4", alpha4, {.unit = "", .min = 0.0, .max = 10.0, .doc = "translation noise from rotation"});
    v.num("z_hit", z_hit, {.unit = "", .min = 0.0, .max = 1.0, .doc = "weight of the hit Gaussian"});
    v.num("z_rand", z_rand, {.unit = "", .min = 0.0, .max = 1.0, .doc = "weight of uniform random returns"});
    v.num("sigma_hit_m", sigma_hit_m, {.unit = "m", .min = 0.001, .max = 5.0, .doc = "std dev of the hit Gaussian"});
    v.num("max_range_m", max_range_m, {.unit = "m", .min = 0.1, .max = 200.0, .doc = "beams beyond are ignored"});
    v.integer("max_beams", max_beams, {.unit = "", .min = 1, .max = 10000, .doc = "beams used per update (evenly spaced)"});
    v.num("beam_weight", beam_weight, {.unit = "", .min = 0.01, .max = 1.0, .doc = "exponent on each beam likelihood"});
    v.num("update_min_d_m", update_min_d_m, {.unit = "m", .min = 0.0, .max = 10.0, .doc = "travel before a sensor update"});
    v.num("update_min_a_rad", update_min_a_rad, {.unit = "rad", .min = 0.0, .max = 6.3, .doc = "turn before a sensor update"});
    v.num("resample_ess_ratio", resample_ess_ratio, {.unit = "", .min = 0.0, .max = 1.0, .doc = "resample when ESS / N drops below"});
    v.num("init_sigma_xy_m", init_sigma_xy_m, {.unit = "m", .min = 0.0, .max = 100.0, .doc = "initial pose std dev, position"});
    v.num("init_sigma_yaw_rad", init_sigma_yaw_rad, {.unit = "rad", .min = 0.0, .max = 10.0, .doc = "initial pose std dev, yaw"});
  }
};

class Amcl {
 public:
  Amcl(core::OccupancyGrid map, AmclParams params, std::uint64_t seed);

  // Samples the particle set around `mean` with the diagonal std devs of the params.
  void initialize(const core::Pose2& mean);
  void initialize(const core::Pose2& mean, const Eigen::Matrix3d& covariance);
  // Odometry pose at the scan, and the scan (laser frame = base_link). Returns true when the
  // filter ran a sensor update.
  bool update(const core::Pose2& odom, const core::LaserScan& scan);

  // Pose of the laser in base_link.
  void setLaserMount(const core::Pose2& mount) { mount_ = mount; }
  core::Pose2 estimate() const { return mean_; }
  Eigen::Matrix3d covariance() const { return cov_; }
  // The known map the filter localizes on.
  const core::OccupancyGrid& map() const { return map_; }
  int particleCount() const { return static_cast<int>(particles_.size()); }
  // map -> odom from the latest estimate and the odometry it was computed with.
  core::Pose2 mapToOdom() const { return mean_.compose(last_odom_.inverse()); }
  int updates() const { return updates_; }
  // Distance to the nearest occupied cell at a map point (m, capped), the sensor model's field.
  double fieldDistance(double x, double y) const;

 private:
  struct Particle {
    core::Pose2 pose;
    double w;
  };
  void motion(const core::Pose2& from, const core::Pose2& to);
  void sense(const core::LaserScan& scan);
  void resample();
  void computeEstimate();

  core::OccupancyGrid map_;
  AmclParams params_;
  core::RandomStream rng_;
  std::vector<float> field_;  // distance to the nearest occupied cell, m
  std::vector<Particle> particles_;
  core::Pose2 mean_;
  Eigen::Matrix3d cov_ = Eigen::Matrix3d::Zero();
  core::Pose2 last_odom_;
  core::Pose2 last_update_odom_;
  bool have_odom_ = false;
  int updates_ = 0;
  core::Pose2 mount_;
};

}  // namespace carbench::slam
