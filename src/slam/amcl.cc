#include "slam/amcl.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include <Eigen/Cholesky>

namespace carbench::slam {

Amcl::Amcl(core::OccupancyGrid map, AmclParams params, std::uint64_t seed)
    : map_(std::move(map)), params_(params), rng_(seed, "amcl") {
  // Chamfer distance transform (two passes, 1 / sqrt 2 weights) of the occupied cells.
  const int w = map_.width, h = map_.height;
  const float inf = 1e9f;
  field_.assign(static_cast<std::size_t>(w) * h, inf);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (map_.at(x, y) >= 65) field_[map_.index(x, y)] = 0.0f;
  const float d1 = 1.0f, d2 = std::sqrt(2.0f);
  auto relax = [&](int x, int y, int nx, int ny, float d) {
    if (nx < 0 || ny < 0 || nx >= w || ny >= h) return;
    float& c = field_[map_.index(x, y)];
    c = std::min(c, field_[map_.index(nx, ny)] + d);
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      relax(x, y, x - 1, y, d1);
      relax(x, y, x, y - 1, d1);
      relax(x, y, x - 1, y - 1, d2);
      relax(x, y, x + 1, y - 1, d2);
    }
  for (int y = h - 1; y >= 0; --y)
    for (int x = w - 1; x >= 0; --x) {
      relax(x, y, x + 1, y, d1);
      relax(x, y, x, y + 1, d1);
      relax(x, y, x + 1, y + 1, d2);
      relax(x, y, x - 1, y + 1, d2);
    }
  for (auto& f : field_) f = std::min(f * static_cast<float>(map_.resolution), 5.0f);
}

double Amcl::fieldDistance(double x, double y) const {
  int cx, cy;
  map_.worldToCell(x, y, &cx, &cy);
  if (!map_.inside(cx, cy)) return 5.0;
  return field_[map_.index(cx, cy)];
}

void Amcl::initialize(const core::Pose2& mean) {
  const double sx = params_.init_sigma_xy_m, sy = params_.init_sigma_yaw_rad;
  initialize(mean, Eigen::Vector3d(sx * sx, sx * sx, sy * sy).asDiagonal());
}

void Amcl::initialize(const core::Pose2& mean, const Eigen::Matrix3d& covariance) {
  Eigen::LLT<Eigen::Matrix3d> llt(covariance + 1e-12 * Eigen::Matrix3d::Identity());
  const Eigen::Matrix3d L = llt.matrixL();
  particles_.clear();
  const int n = params_.max_particles;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = L * Eigen::Vector3d(rng_.normal(), rng_.normal(), rng_.normal());
    particles_.push_back({{mean.x + d(0), mean.y + d(1), core::wrapAngle(mean.yaw + d(2))}, 1.0 / n});
  }
  have_odom_ = false;
  computeEstimate();
}

void Amcl::motion(const core::Pose2& from, const core::Pose2& to) {
  const double dx = to.x - from.x, dy = to.y - from.y;
  const double trans = std::hypot(dx, dy);
  // Rotation before the translation; ill-defined when barely moving (or backing up slightly).
  double rot1 = trans < 0.01 ? 0.0 : core::angleDiff(std::atan2(dy, dx), from.yaw);
  double fwd = 1.0;
  if (std::abs(rot1) > core::kPi / 2) {  // driving backwards
    rot1 = core::wrapAngle(rot1 + core::kPi);
    fwd = -1.0;
  }
  const double rot2 = core::angleDiff(core::angleDiff(to.yaw, from.yaw), rot1);
  const auto& p = params_;
  const double s_rot1 = std::sqrt(p.alpha1 * rot1 * rot1 + p.alpha2 * trans * trans);
  const double s_trans = std::sqrt(p.alpha3 * trans * trans + p.alpha4 * (rot1 * rot1 + rot2 * rot2));
  const double s_rot2 = std::sqrt(p.alpha1 * rot2 * rot2 + p.alpha2 * trans * trans);
  for (auto& q : particles_) {
    const double r1 = rot1 - rng_.normal(0.0, s_rot1);
    const double t = fwd * (trans - rng_.normal(0.0, s_trans));
    const double r2 = rot2 - rng_.normal(0.0, s_rot2);
    q.pose.x += t * std::cos(q.pose.yaw + r1);
    q.pose.y += t * std::sin(q.pose.yaw + r1);
    q.pose.yaw = core::wrapAngle(q.pose.yaw + r1 + r2);
  }
}

void Amcl::sense(const core::LaserScan& scan) {
  const int n = static_cast<int>(scan.ranges.size());
  if (n == 0) return;
  const int step = std::max(1, n / params_.max_beams);
  struct Beam {
    double x, y;
  };
  std::vector<Beam> beams;
  for (int i = 0; i < n; i += step) {
    const double r = scan.ranges[static_cast<std::size_t>(i)];
    if (!std::isfinite(r) || r <= scan.range_min || r >= std::min(params_.max_range_m, scan.range_max)) continue;
    const double a = scan.angle_min + i * scan.angle_increment;
    const double lx = r * std::cos(a), ly = r * std::sin(a);
    const double mc = std::cos(mount_.yaw), ms = std::sin(mount_.yaw);
    beams.push_back({mount_.x + mc * lx - ms * ly, mount_.y + ms * lx + mc * ly});
  }
  if (beams.empty()) return;
  const double inv2s2 = 1.0 / (2.0 * params_.sigma_hit_m * params_.sigma_hit_m);
  const double rand_term = params_.z_rand / params_.max_range_m;
  std::vector<double> logw(particles_.size());
  double max_lw = -1e300;
  for (std::size_t k = 0; k < particles_.size(); ++k) {
    const auto& p = particles_[k].pose;
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    double lw = 0.0;
    for (const auto& b : beams) {
      const double d = fieldDistance(p.x + c * b.x - s * b.y, p.y + s * b.x + c * b.y);
      lw += std::log(params_.z_hit * std::exp(-d * d * inv2s2) + rand_term);
    }
    logw[k] = params_.beam_weight * lw + std::log(std::max(particles_[k].w, 1e-300));
    max_lw = std::max(max_lw, logw[k]);
  }
  double sum = 0.0;
  for (std::size_t k = 0; k < particles_.size(); ++k) {
    particles_[k].w = std::exp(logw[k] - max_lw);
    sum += particles_[k].w;
  }
  for (auto& q : particles_) q.w /= sum;
}

void Amcl::resample() {
  double sum2 = 0.0;
  for (const auto& q : particles_) sum2 += q.w * q.w;
  const double ess = 1.0 / sum2;
  if (ess >= params_.resample_ess_ratio * static_cast<double>(particles_.size())) return;
  // Low-variance sampling; the number drawn adapts with the KLD bound over occupied bins.
  std::vector<Particle> out;
  out.reserve(particles_.size());
  std::set<std::tuple<int, int, int>> bins;
  std::vector<double> cdf(particles_.size());
  double acc = 0.0;
  for (std::size_t i = 0; i < particles_.size(); ++i) cdf[i] = (acc += particles_[i].w);
  const int max_n = params_.max_particles;
  int needed = params_.min_particles;
  const double u0 = rng_.uniform();
  // The comb spacing assumes max_n draws; drawing stops early once the KLD bound is met.
  const double spacing = 1.0 / max_n;
  std::size_t j = 0;
  for (int m = 0; m < max_n; ++m) {
    const double u = (u0 + m) * spacing;
    while (j + 1 < cdf.size() && cdf[j] < u) ++j;
    out.push_back({particles_[j].pose, 1.0});
    const auto& p = particles_[j].pose;
    bins.insert({static_cast<int>(std::floor(p.x / params_.bin_xy_m)), static_cast<int>(std::floor(p.y / params_.bin_xy_m)),
                 static_cast<int>(std::floor(p.yaw / params_.bin_yaw_rad))});
    const int k = static_cast<int>(bins.size());
    if (k > 1) {
      const double a = 2.0 / (9.0 * (k - 1));
      const double b = 1.0 - a + std::sqrt(a) * params_.kld_z;
      needed = std::clamp(static_cast<int>(std::ceil((k - 1) / (2.0 * params_.kld_err) * b * b * b)), params_.min_particles, max_n);
    }
    if (static_cast<int>(out.size()) >= needed && m + 1 >= params_.min_particles) {
      // Stop only once the comb has spread over the whole distribution: shuffle-free early stop
      // would bias toward the first particles, so keep every (max_n / needed)-th draw instead.
      break;
    }
  }
  if (static_cast<int>(out.size()) < max_n) {
    // Re-draw the chosen number with an even comb over the whole CDF (unbiased).
    const int n = static_cast<int>(out.size());
    out.clear();
    const double sp = 1.0 / n;
    const double v0 = rng_.uniform() * sp;
    j = 0;
    for (int m = 0; m < n; ++m) {
      const double u = v0 + m * sp;
      while (j + 1 < cdf.size() && cdf[j] < u) ++j;
      out.push_back({particles_[j].pose, 1.0});
    }
  }
  for (auto& q : out) q.w = 1.0 / static_cast<double>(out.size());
  particles_ = std::move(out);
}

void Amcl::computeEstimate() {
  double wx = 0, wy = 0, ws = 0, wc = 0, wsum = 0;
  for (const auto& q : particles_) {
    wx += q.w * q.pose.x;
    wy += q.w * q.pose.y;
    ws += q.w * std::sin(q.pose.yaw);
    wc += q.w * std::cos(q.pose.yaw);
    wsum += q.w;
  }
  if (wsum <= 0.0) return;
  mean_ = {wx / wsum, wy / wsum, std::atan2(ws, wc)};
  cov_.setZero();
  for (const auto& q : particles_) {
    const Eigen::Vector3d d(q.pose.x - mean_.x, q.pose.y - mean_.y, core::angleDiff(q.pose.yaw, mean_.yaw));
    cov_ += q.w / wsum * d * d.transpose();
  }
}

bool Amcl::update(const core::Pose2& odom, const core::LaserScan& scan) {
  if (particles_.empty()) return false;
  if (!have_odom_) {
    last_odom_ = odom;
    last_update_odom_ = odom;
    have_odom_ = true;
  }
  motion(last_odom_, odom);
  last_odom_ = odom;
  const core::Pose2 moved = last_update_odom_.between(odom);
  bool updated = false;
  if (std::hypot(moved.x, moved.y) >= params_.update_min_d_m || std::abs(moved.yaw) >= params_.update_min_a_rad || updates_ == 0) {
    sense(scan);
    resample();
    last_update_odom_ = odom;
    ++updates_;
    updated = true;
  }
  computeEstimate();
  return updated;
}

}  // namespace carbench::slam
