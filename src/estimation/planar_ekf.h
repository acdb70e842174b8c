// The EKF's math: state (x, y, yaw, v, omega, gyro z bias) in the world frame, a
// constant-velocity unicycle process model and scalar measurement updates in Joseph form.
// Units: m, rad, m/s, rad/s. The bias is the sixth state always; with bias estimation off it
// has zero variance and zero process noise, so no update ever moves it.
#pragma once

#include <Eigen/Core>

#include "core/se2.h"

namespace carbench::estimation {

class PlanarEkf {
 public:
  static constexpr int kX = 0, kY = 1, kYaw = 2, kV = 3, kOmega = 4, kBias = 5, kSize = 6;
  using Vector = Eigen::Matrix<double, kSize, 1>;
  using RowVector = Eigen::Matrix<double, 1, kSize>;
  using Matrix = Eigen::Matrix<double, kSize, kSize>;

  // Starts at `pose` at rest, at time `stamp`, with covariance `p0`.
  void reset(const core::Pose2& pose, double stamp, const Matrix& p0);

  // Predicts forward by `dt` (s, > 0): the pose moves along the arc of constant (v, omega)
  // (exact arc for the mean, midpoint Jacobian), and Q = diag(q) * dt with `q` the process
  // noise densities (m^2/s, m^2/s, rad^2/s, (m/s)^2/s, (rad/s)^2/s, (rad/s)^2/s).
  void predict(double dt, const Vector& q);

  // Scalar Kalman update of measurement z = h x + noise(r) with the innovation given (so an
  // angle can be differenced on the circle by the caller). Returns the state change.
  // Ignored (returns zero) when the innovation variance is not positive or not finite.
  Vector update(const RowVector& h, double innovation, double r);

  // Fixed-gain update: x += k * innovation, P = (I - k h) P (I - k h)^T + k r k^T (Joseph
  // form, the true covariance for any gain).
  void applyGain(const Vector& k, const RowVector& h, double innovation, double r);

  static RowVector unitRow(int i) {
    RowVector h = RowVector::Zero();
    h(i) = 1.0;
    return h;
  }

  const Vector& x() const { return x_; }
  const Matrix& P() const { return p_; }
  double time() const { return time_; }
  void setTime(double t) { time_ = t; }
  core::Pose2 pose() const { return {x_(kX), x_(kY), x_(kYaw)}; }

 private:
  Vector x_ = Vector::Zero();
  Matrix p_ = Matrix::Zero();
  double time_ = 0.0;
};

}  // namespace carbench::estimation
