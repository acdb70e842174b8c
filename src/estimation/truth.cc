#include "estimation/truth.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"
#include "estimation/kinematics.h"

namespace carbench::estimation {

void TruthEstimator::reset(const core::Pose2& initial_pose, double stamp) {
  pose_ = {initial_pose.x, initial_pose.y, core::wrapAngle(initial_pose.yaw)};
  stamp_ = stamp;
  vx_ = vy_ = wz_ = 0.0;
}

void TruthEstimator::onGroundTruth(const core::GroundTruth& msg) {
  if (msg.stamp < stamp_) return;
  pose_ = {msg.pose.x, msg.pose.y, core::wrapAngle(msg.pose.yaw)};
  stamp_ = msg.stamp;
  vx_ = msg.linear_velocity.x();
  vy_ = msg.linear_velocity.y();
  wz_ = msg.angular_velocity.z();
}

core::Odometry TruthEstimator::estimate(double now) const {
  core::Odometry out;
  out.stamp = now;
  out.frame = core::Frame::kMap;
  out.child_frame = core::Frame::kBaseLink;
  out.pose = pose_;
  out.linear_x = vx_;
  out.linear_y = vy_;
  out.angular_z = wz_;
  const double dt = std::clamp(now - stamp_, 0.0, params_.max_prediction_s);
  if (params_.predict && dt > 0.0) {
    // Along the arc of the forward velocity; the (small) lateral velocity moves the car sideways.
    core::Pose2 p = integrateArc(pose_, vx_ * dt, wz_ * dt);
    const double mid = pose_.yaw + 0.5 * wz_ * dt;
    p.x -= std::sin(mid) * vy_ * dt;
    p.y += std::cos(mid) * vy_ * dt;
    out.pose = p;
  }
  return out;
}

}  // namespace carbench::estimation
