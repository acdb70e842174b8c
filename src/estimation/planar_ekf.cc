#include "estimation/planar_ekf.h"

#include <cmath>

#include "core/angles.h"
#include "estimation/kinematics.h"

namespace carbench::estimation {

void PlanarEkf::reset(const core::Pose2& pose, double stamp, const Matrix& p0) {
  x_.setZero();
  x_(kX) = pose.x;
  x_(kY) = pose.y;
  x_(kYaw) = core::wrapAngle(pose.yaw);
  p_ = p0;
  time_ = stamp;
}

void PlanarEkf::predict(double dt, const Vector& q) {
  if (!(dt > 0.0)) return;
  const double yaw = x_(kYaw), v = x_(kV), w = x_(kOmega);
  const double heading = yaw + 0.5 * w * dt;
  const double c = std::cos(heading), s = std::sin(heading);
  Matrix f = Matrix::Identity();
  f(kX, kYaw) = -v * dt * s;
  f(kX, kV) = dt * c;
  f(kX, kOmega) = -0.5 * v * dt * dt * s;
  f(kY, kYaw) = v * dt * c;
  f(kY, kV) = dt * s;
  f(kY, kOmega) = 0.5 * v * dt * dt * c;
  f(kYaw, kOmega) = dt;

  const core::Pose2 next = integrateArc(pose(), v * dt, w * dt);
  x_(kX) = next.x;
  x_(kY) = next.y;
  x_(kYaw) = next.yaw;
  p_ = f * p_ * f.transpose();
  p_.diagonal() += q * dt;
  p_ = 0.5 * (p_ + p_.transpose());
  time_ += dt;
}

PlanarEkf::Vector PlanarEkf::update(const RowVector& h, double innovation, double r) {
  const double s = (h * p_ * h.transpose())(0, 0) + r;
  if (!(s > 0.0) || !std::isfinite(s) || !std::isfinite(innovation)) return Vector::Zero();
  const Vector k = p_ * h.transpose() / s;
  applyGain(k, h, innovation, r);
  return k * innovation;
}

void PlanarEkf::applyGain(const Vector& k, const RowVector& h, double innovation, double r) {
  x_ += k * innovation;
  x_(kYaw) = core::wrapAngle(x_(kYaw));
  const Matrix a = Matrix::Identity() - k * h;
  p_ = a * p_ * a.transpose() + r * k * k.transpose();
  p_ = 0.5 * (p_ + p_.transpose());
}

}  // namespace carbench::estimation
