#include "control/mpc.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/angles.h"
#include "core/path_geometry.h"

namespace carbench::control {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSigma = 1e-6;  // ADMM proximal term: keeps K positive definite
constexpr double kAlpha = 1.6;   // ADMM over-relaxation
constexpr int kRhoInterval = 25;  // ADMM iterations between step adaptations

// C = [I; D] (D the first difference, row 0 the step from u_{-1}) is applied in O(N).
void applyC(int n, const Eigen::VectorXd& v, Eigen::VectorXd& out) {
  out.head(n) = v;
  out(n) = v(0);
  for (int k = 1; k < n; ++k) out(n + k) = v(k) - v(k - 1);
}

void applyCt(int n, const Eigen::VectorXd& w, Eigen::VectorXd& out) {
  out = w.head(n);
  for (int k = 0; k + 1 < n; ++k) out(k) += w(n + k) - w(n + k + 1);
  out(n - 1) += w(2 * n - 1);
}

// H(0:m, 0:m) += ax x' + by y' in one pass over H (ax = a x and by = b y, scaled by the caller):
// each element gets exactly what H += a x x' and then H += b y y' as Eigen outer products add,
// (H_ij + x_j ax_i) + y_j by_i, at half the passes over H.
template <class X, class Y>
void addOuterProducts(Eigen::MatrixXd& h, int m, const Eigen::VectorXd& ax, const X& x, const Eigen::VectorXd& by,
                      const Y& y) {
  for (int j = 0; j < m; ++j) {
    const double xj = x(j), yj = y(j);
    double* col = h.col(j).data();
    for (int i = 0; i < m; ++i) col[i] = (col[i] + xj * ax(i)) + yj * by(i);
  }
}

}  // namespace

Mpc::Mpc(const MpcParams& params) : PathTracker(params.tracking), params_(params) {}

void Mpc::resetLaw() {
  sent_.clear();
  have_model_ = false;
  w_model_ = 0.0;
  bias_ = 0.0;
  solution_ = {};
  have_warm_ = false;
}

void Mpc::resize(int n) {
  if (n == n_) return;
  n_ = n;
  h_.setZero(n, n);
  k_.setZero(n, n);
  g_state_.setZero(3, n);
  for (auto* v : {&g_, &u_, &v_, &kappa_, &u_max_, &tmp_, &xt_, &scaled_d_, &scaled_psi_}) v->setZero(n);
  for (auto* v : {&z_, &y_, &lo_, &hi_, &cu_, &z_old_, &rel_}) v->setZero(2 * n);
  rhs_.setZero(n);
  // llt_ sizes itself on its first compute() (assigning LLT(n) would copy its unset info()).
  have_warm_ = false;
}

double Mpc::steer(const TrackingState& st) {
  const ControllerInput& in = *st.input;
  const double h = st.dt > 0.0 ? st.dt : 0.02;
  const int n = std::clamp(static_cast<int>(std::lround(params_.horizon_s / h)), 1, 500);
  resize(n);
  const TrackingParams& tp = trackingParams();
  const double delay = tp.delay_compensation ? tp.delay_s : 0.0;
  const double a = std::exp(-h / params_.model_tau_s);

  // The command published last tick went through the limiter: record what was really sent.
  if (!sent_.empty()) sent_.back().cmd = {in.last_cmd_v, in.last_cmd_omega};
  updateDisturbance(in, h, delay);
  const Motion m = predictThroughDelay(in, delay);
  const core::PathProjection proj =
      core::projectOntoPath(path(), m.pose.x, m.pose.y, progress().segment, static_cast<std::size_t>(tp.search_back),
                            static_cast<std::size_t>(tp.search_ahead));
  // From here on w is the part of the yaw rate the commands make.
  const ErrorState x0{proj.lateral, core::angleDiff(m.pose.yaw, proj.yaw), m.w - bias_};
  horizonProfile(st.v, m.v, proj, h, a);
  const double u_prev = in.last_cmd_omega;
  buildQp(x0, h, a, u_prev);

  // 5. Solve under the constraints.
  const LimitParams& lim = tp.limits;
  const double rate_max = lim.max_angular_accel > 0.0 ? lim.max_angular_accel * h : kInf;
  solve(u_prev, rate_max);
  recordSolution(x0, h, a, u_prev, rate_max);

  // Remember the command (the limiter's result replaces it next tick); keep one older than the delay.
  sent_.push(in.stamp, {st.v, u_(0)}, delay);
  return u_(0);
}

void Mpc::updateDisturbance(const ControllerInput& in, double h, double delay) {
  // The measured yaw rate minus what the model makes of this controller's own commands
  // (delayed and lagged), low-passed; it absorbs a calibration error as an integrator would.
  if (params_.disturbance_cutoff_hz <= 0.0) return;
  if (!have_model_) {
    w_model_ = in.omega;
    have_model_ = true;
    return;
  }
  double active = w_model_;
  for (const auto& c : sent_) {
    if (c.stamp + delay <= in.stamp - 0.5 * h) active = c.cmd.omega;
  }
  w_model_ += (1.0 - std::exp(-h / params_.model_tau_s)) * (active - w_model_);
  bias_ = lowPassStep(bias_, in.omega - w_model_, h, params_.disturbance_cutoff_hz);
}

Mpc::Motion Mpc::predictThroughDelay(const ControllerInput& in, double delay) {
  Motion m{in.pose, in.v, in.omega};
  if (delay <= 0.0) return m;
  // The car's yaw rate tends to the command plus the disturbance.
  const double tau = params_.model_tau_s;
  const double bias = bias_;
  double tv = in.v, tw = in.omega - bias;  // before any recorded command the car keeps its motion
  std::size_t k = 0;
  const auto adopt = [&](double until) {
    while (k < sent_.size() && sent_[k].stamp + delay <= until) {
      tv = sent_[k].cmd.v;
      tw = sent_[k].cmd.omega;
      ++k;
    }
  };
  adopt(in.stamp);
  double t = in.stamp;
  const double end = in.stamp + delay;
  while (t < end - 1e-12) {
    double next = std::min(end, t + 0.005);
    if (k < sent_.size()) next = std::min(next, sent_[k].stamp + delay);
    const double dt = next - t;
    if (dt > 0.0) {
      const double b = 1.0 - std::exp(-dt / tau);
      const double v_mid = m.v + 0.5 * b * (tv - m.v), w_mid = m.w + 0.5 * b * (tw + bias - m.w);
      m.pose = predictPose(m.pose, v_mid, w_mid, dt);
      m.v += b * (tv - m.v);
      m.w += b * (tw + bias - m.w);
    }
    t = next;
    adopt(t + 1e-12);
  }
  debug_.predicted = m.pose;
  return m;
}

void Mpc::horizonProfile(double v_cmd, double vel, const core::PathProjection& projection, double h, double a) {
  const LimitParams& lim = trackingParams().limits;
  const core::Path& p = path();
  double s = projection.s, vel_k = vel;
  const std::size_t hint = projection.segment;
  const double dv = lim.max_linear_accel > 0.0 ? lim.max_linear_accel * h : kInf;
  for (int k = 0; k < n_; ++k) {
    const core::PathPoint ref = core::interpolateAtS(p, s, hint);
    if (k > 0) v_cmd = std::clamp(std::min(std::abs(ref.v), lim.max_linear), v_cmd - dv, v_cmd + dv);
    v_(k) = vel_k;
    kappa_(k) = ref.kappa;
    u_max_(k) = lim.max_angular;
    s += h * vel_k;
    vel_k = a * vel_k + (1.0 - a) * v_cmd;
  }
}

void Mpc::buildQp(const ErrorState& x0, double h, double a, double u_prev) {
  h_.setZero();
  g_.setZero();
  addStateCost(x0, h, a);
  addInputCost(h, u_prev);
}

void Mpc::addStateCost(const ErrorState& x0, double h, double a) {
  const int n = n_;
  const double bias = bias_;
  Eigen::VectorXd& gd = tmp_;  // rows of G_k for d, psi and w (reuse preallocated storage)
  auto gpsi = g_state_.row(1).transpose();
  auto gw = g_state_.row(2).transpose();
  gd.setZero();
  g_state_.setZero();
  double fd = x0.d, fpsi = x0.psi, fw = x0.w;
  for (int k = 0; k < n; ++k) {
    const double vk = v_(k), kk = kappa_(k);
    // x_{k+1} from x_k (old values on the right).
    gd.head(k + 1) += h * vk * gpsi.head(k + 1);
    fd += h * vk * fpsi;
    gpsi.head(k + 1) += h * gw.head(k + 1);
    fpsi += h * (fw + bias - vk * kk);
    gw.head(k + 1) *= a;
    gw(k) += 1.0 - a;
    fw *= a;
    const double factor = k + 1 == n ? params_.terminal_factor : 1.0;
    const double qd = 2.0 * h * factor * params_.lateral_weight;
    const double qp = 2.0 * h * factor * params_.heading_weight;
    const int m = k + 1;  // only the first m entries are non-zero
    scaled_d_.head(m) = qd * gd.head(m);
    scaled_psi_.head(m) = qp * gpsi.head(m);
    addOuterProducts(h_, m, scaled_d_, gd, scaled_psi_, gpsi);
    g_.head(m) += qd * fd * gd.head(m) + qp * fpsi * gpsi.head(m);
  }
}

void Mpc::addInputCost(double h, double u_prev) {
  const double ru = 2.0 * h * params_.input_weight;
  const double rd = 2.0 * params_.rate_weight / h;
  for (int k = 0; k < n_; ++k) {
    h_(k, k) += ru + rd;
    g_(k) -= ru * v_(k) * kappa_(k);
    if (k == 0) {
      g_(0) -= rd * u_prev;
    } else {
      h_(k - 1, k - 1) += rd;
      h_(k, k - 1) -= rd;
      h_(k - 1, k) -= rd;
    }
  }
}

void Mpc::recordSolution(const ErrorState& x0, double h, double a, double u_prev, double rate_max) {
  const int n = n_;
  const double bias = bias_;
  solution_.u.assign(u_.data(), u_.data() + n);
  solution_.u_max.assign(u_max_.data(), u_max_.data() + n);
  solution_.rate_max = rate_max;
  solution_.previous_u = u_prev;
  solution_.lateral.assign(static_cast<std::size_t>(n), 0.0);
  solution_.heading.assign(static_cast<std::size_t>(n), 0.0);
  double dd = x0.d, pp = x0.psi, ww = x0.w;
  for (int k = 0; k < n; ++k) {
    const double d_next = dd + h * v_(k) * pp;
    const double p_next = pp + h * (ww + bias - v_(k) * kappa_(k));
    ww = a * ww + (1.0 - a) * u_(k);
    dd = d_next;
    pp = p_next;
    solution_.lateral[static_cast<std::size_t>(k)] = dd;
    solution_.heading[static_cast<std::size_t>(k)] = pp;
  }
}

void Mpc::solve(double u_prev, double rate_max) {
  setBounds(u_prev, rate_max);
  llt_.compute(h_);
  rhs_ = -g_;
  u_ = llt_.solve(rhs_);
  solution_.iterations = 0;
  solution_.converged = true;
  if (feasible(u_, u_prev, rate_max)) {
    have_warm_ = false;  // the constraints are inactive: nothing to warm-start from
    return;
  }
  runAdmm();
  // Project onto the constraints step by step, so the sequence is feasible whatever ADMM reached.
  projectOntoConstraints(u_prev, rate_max);
}

void Mpc::setBounds(double u_prev, double rate_max) {
  const int n = n_;
  for (int k = 0; k < n; ++k) {
    lo_(k) = -u_max_(k);
    hi_(k) = u_max_(k);
    lo_(n + k) = -rate_max;
    hi_(n + k) = rate_max;
  }
  lo_(n) += u_prev;
  hi_(n) += u_prev;
}

bool Mpc::feasible(const Eigen::VectorXd& u, double u_prev, double rate_max) const {
  double prev = u_prev;
  for (int k = 0; k < n_; ++k) {
    if (std::abs(u(k)) > u_max_(k) + 1e-9 || std::abs(u(k) - prev) > rate_max + 1e-9) return false;
    prev = u(k);
  }
  return true;
}

void Mpc::runAdmm() {
  // ADMM (OSQP's iteration) on min 1/2 u'Hu + g'u s.t. lo <= C u <= hi, with OSQP's rule for
  // adapting the step rho to the ratio of the scaled residuals every kRhoInterval iterations.
  double rho = std::max(1e-9, 0.1 * h_.diagonal().mean());
  factorKkt(rho);
  warmStart();
  applyC(n_, u_, cu_);
  z_ = cu_.cwiseMax(lo_).cwiseMin(hi_);
  bool converged = false;
  int it = 0;
  for (; it < params_.max_iterations && !converged; ++it) {
    const auto [primal, dual] = admmStep(rho);
    converged = primal < params_.tolerance && dual < params_.tolerance;
    if (!converged && (it + 1) % kRhoInterval == 0) adaptRho(primal, dual, &rho);
  }
  solution_.iterations = it;
  solution_.converged = converged;
  have_warm_ = true;
}

void Mpc::factorKkt(double rho) {
  const int n = n_;
  k_ = h_;
  k_.diagonal().array() += kSigma;
  // + rho C'C, with C'C = I + D'D tridiagonal.
  for (int k = 0; k < n; ++k) {
    k_(k, k) += rho * (k + 1 < n ? 3.0 : 2.0);
    if (k + 1 < n) {
      k_(k, k + 1) -= rho;
      k_(k + 1, k) -= rho;
    }
  }
  llt_.compute(k_);
}

void Mpc::warmStart() {
  const int n = n_;
  if (!have_warm_) {
    y_.setZero();
    return;
  }
  // The previous solution shifted by one tick (u_ already holds the unconstrained one; start
  // from the shifted constrained one instead).
  for (int i = 0; i + 1 < n; ++i) {
    u_(i) = solution_.u.size() == static_cast<std::size_t>(n) ? solution_.u[static_cast<std::size_t>(i + 1)] : u_(i);
  }
  for (int i = 0; i + 1 < n; ++i) {
    y_(i) = y_(i + 1);
    y_(n + i) = y_(n + i + 1);
  }
}

std::pair<double, double> Mpc::admmStep(double rho) {
  const int n = n_;
  Eigen::VectorXd& x = u_;
  rel_ = rho * z_ - y_;
  applyCt(n, rel_, tmp_);
  rhs_ = kSigma * x - g_ + tmp_;
  xt_ = llt_.solve(rhs_);
  applyC(n, xt_, cu_);
  z_old_ = z_;
  rel_ = kAlpha * cu_ + (1.0 - kAlpha) * z_old_;
  z_ = (rel_ + y_ / rho).cwiseMax(lo_).cwiseMin(hi_);
  y_ += rho * (rel_ - z_);
  x = kAlpha * xt_ + (1.0 - kAlpha) * x;
  applyC(n, x, cu_);
  const double primal = (cu_ - z_).lpNorm<Eigen::Infinity>();
  rel_ = z_ - z_old_;
  applyCt(n, rel_, xt_);
  const double dual = rho * xt_.lpNorm<Eigen::Infinity>();
  return {primal, dual};
}

void Mpc::adaptRho(double primal, double dual, double* rho) {
  xt_.noalias() = h_ * u_;
  const double p_scale = std::max({cu_.lpNorm<Eigen::Infinity>(), z_.lpNorm<Eigen::Infinity>(), 1e-12});
  applyCt(n_, y_, tmp_);
  const double d_scale = std::max({xt_.lpNorm<Eigen::Infinity>(), tmp_.lpNorm<Eigen::Infinity>(), g_.lpNorm<Eigen::Infinity>(), 1e-12});
  const double ratio = std::sqrt((primal / p_scale) / std::max(dual / d_scale, 1e-300));
  if (ratio > 5.0 || ratio < 0.2) {
    *rho = std::clamp(*rho * ratio, 1e-9, 1e9);
    factorKkt(*rho);
  }
}

void Mpc::projectOntoConstraints(double u_prev, double rate_max) {
  double prev = u_prev;
  for (int k = 0; k < n_; ++k) {
    double lo = std::max(-u_max_(k), prev - rate_max), hi = std::min(u_max_(k), prev + rate_max);
    if (lo > hi) lo = hi = prev > u_max_(k) ? prev - rate_max : prev + rate_max;  // previous outside the box
    u_(k) = std::clamp(u_(k), lo, hi);
    prev = u_(k);
  }
}

}  // namespace carbench::control
