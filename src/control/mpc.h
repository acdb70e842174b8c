// Model predictive path tracking (registry name "mpc"): a linear time-varying MPC on the
// path-frame error dynamics of a differential car, solved every control tick as a small dense
// QP by a hand-written ADMM solver (no allocation per tick; warm-started from the previous
// solution shifted by one tick).
//
// Each tick (after the shared steps of tracker.h, which give the speed v of this tick):
//  1. Delay: starting from the estimated pose, speed and yaw rate, the car is simulated
//     through delay_s (when delay_compensation is on) with this controller's own commands of
//     the last delay_s (the commands still in flight) and the first-order motor lag
//     model_tau_s on both the speed and the yaw rate (which tends to the command plus b); the
//     result is projected onto the path:
//     lateral offset d0 (m, positive left of the path), heading error psi0 = car yaw - path yaw
//     (rad), yaw rate w0 (rad/s). debug().predicted is that pose.
//  2. Horizon: N = round(horizon_s / dt) steps of the control period h = dt. The commanded speed
//     follows the path's reference speed from v within limits.max_linear and
//     limits.max_linear_accel; the car's speed lags it (model_tau_s); the arc length, the
//     path curvature kappa_k and the speed v_k at each step follow from it. The speed is not a
//     decision variable: its box and rate constraints hold by construction.
//  0. Disturbance: b = low-pass(measured yaw rate - the model's yaw rate from the commands
//     sent, delayed and lagged), cutoff disturbance_cutoff_hz; it plays the part of an integrator
//     (a wheel-radius or track calibration error shows up as such a yaw-rate offset).
//  3. Model (Euler, linearised about the path):
//       d_{k+1} = d_k + h v_k psi_k
//       psi_{k+1} = psi_k + h (w_k + b - v_k kappa_k)
//       w_{k+1} = a w_k + (1 - a) u_k,  a = exp(-h / model_tau_s)
//     with u_k the commanded yaw rate, the decision variables (u_0 is this tick's command).
//  4. Cost, per second of horizon (each step weighted by h):
//       sum_k lateral_weight d_k^2 + heading_weight psi_k^2              (k = 1..N; the last
//             step times terminal_factor)
//           + input_weight (u_k - v_k kappa_k)^2 + rate_weight ((u_k - u_{k-1}) / h)^2
//     with u_{-1} the previous command.
//  5. Constraints: |u_k| <= limits.max_angular and |u_k - u_{k-1}| <= limits.max_angular_accel * h
//     (when that limit is > 0). The unconstrained minimiser is taken when it satisfies them;
//     otherwise ADMM runs (at most max_iterations, until the residuals are below tolerance),
//     and its result is projected onto the constraints step by step, so the returned sequence
//     never violates them.
// MuJoCo-free; Eigen only.
#pragma once

#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "control/command_history.h"
#include "control/tracker.h"

namespace carbench::control {

struct MpcParams {
  double horizon_s = 1.0;
  double model_tau_s = 0.08;
  // Defaults chosen after `carbench tune` searches on the standard track, delay stress and low
  // friction (behind the EKF's noise a smoother command tracks better than a stiffer one), with
  // enough lateral weight to pull a 0.2 m offset in within 5 s.
  double lateral_weight = 5000.0;
  double heading_weight = 100.0;
  double input_weight = 1.0;
  double rate_weight = 0.5;
  double terminal_factor = 5.0;
  double disturbance_cutoff_hz = 0.2;
  int max_iterations = 400;
  double tolerance = 1e-5;
  TrackingParams tracking;

  // The MPC models the delay by default, like pure pursuit.
  MpcParams() { tracking.delay_compensation = true; }

  template <class V>
  void visit(V& v) {
    v.num("horizon_s", horizon_s, {.unit = "s", .min = 0.04, .max = 5.0, .doc = "prediction horizon; N = round(horizon_s / control period) steps"});
    v.num("model_tau_s", model_tau_s, {.unit = "s", .min = 0.001, .max = 2.0, .doc = "first-order motor lag of the prediction model (speed and yaw rate), as car.motor.tau_s"});
    v.num("lateral_weight", lateral_weight, {.unit = "1/(m^2 s)", .min = 0.0, .max = 1e9, .doc = "cost of the lateral offset from the path"});
    v.num("heading_weight", heading_weight, {.unit = "1/(rad^2 s)", .min = 0.0, .max = 1e9, .doc = "cost of the heading error"});
    v.num("input_weight", input_weight, {.unit = "s/rad^2", .min = 0.0, .max = 1e9, .doc = "cost of the yaw rate command minus the path's v * kappa"});
    v.num("rate_weight", rate_weight, {.unit = "s^3/rad^2", .min = 1e-9, .max = 1e9, .doc = "cost of the yaw rate command's rate of change (smoothness; > 0 keeps the QP strictly convex)"});
    v.num("terminal_factor", terminal_factor, {.unit = "", .min = 0.0, .max = 1e6, .doc = "the last horizon step's lateral and heading cost is multiplied by this"});
    v.num("disturbance_cutoff_hz", disturbance_cutoff_hz, {.unit = "Hz", .min = 0.0, .max = 10.0, .doc = "low-pass cutoff of the yaw-rate disturbance estimate (measured yaw rate minus the model's response to the commands), which the model adds to every step; 0 disables"});
    v.integer("max_iterations", max_iterations, {.unit = "", .min = 1, .max = 100000, .doc = "ADMM iterations at most per tick (only when a constraint is active)"});
    v.num("tolerance", tolerance, {.unit = "rad/s", .min = 1e-12, .max = 1.0, .doc = "ADMM stops when the primal and dual residuals are below this"});
    tracking.visit(v);
  }
};

// The solution of one tick, for tests and debugging.
struct MpcSolution {
  std::vector<double> u;        // rad/s, the commanded yaw rates over the horizon (u[0] is sent)
  std::vector<double> lateral;  // m, predicted d_1 .. d_N
  std::vector<double> heading;  // rad, predicted psi_1 .. psi_N
  std::vector<double> u_max;    // rad/s, the box bound of each step
  double rate_max = 0.0;        // rad/s per step, the rate bound (infinite when disabled)
  double previous_u = 0.0;      // rad/s, u_{-1}
  int iterations = 0;           // ADMM iterations (0: the unconstrained minimiser was feasible)
  bool converged = true;
};

class Mpc final : public PathTracker {
 public:
  explicit Mpc(const MpcParams& params = {});
  const MpcParams& params() const { return params_; }
  const MpcSolution& lastSolution() const { return solution_; }

 protected:
  double steer(const TrackingState& state) override;
  void resetLaw() override;

 private:
  // The car after the delay (step 1): pose, speed (m/s) and yaw rate (rad/s).
  struct Motion {
    core::Pose2 pose;
    double v = 0.0;
    double w = 0.0;
  };
  // The path-frame error state x_0 of the model (step 3): lateral offset d (m), heading error
  // psi (rad) and the part w (rad/s) of the yaw rate that the commands make (without b).
  struct ErrorState {
    double d = 0.0;
    double psi = 0.0;
    double w = 0.0;
  };

  void resize(int n);
  // Step 0: advances the model's yaw rate and the low-passed disturbance bias_.
  void updateDisturbance(const ControllerInput& in, double h, double delay);
  // Step 1: the car simulated through `delay` with the commands in flight and the motor lag.
  Motion predictThroughDelay(const ControllerInput& in, double delay);
  // Step 2: fills v_, kappa_ and u_max_ over the horizon, from the commanded speed v_cmd and
  // the car's speed `vel` at the projection.
  void horizonProfile(double v_cmd, double vel, const core::PathProjection& projection, double h, double a);
  // Steps 3.-4.: the condensed QP 1/2 u' H u + g' u in h_, g_.
  void buildQp(const ErrorState& x0, double h, double a, double u_prev);
  void addStateCost(const ErrorState& x0, double h, double a);
  void addInputCost(double h, double u_prev);
  // The predicted errors of the chosen sequence, into solution_ (for tests and debugging).
  void recordSolution(const ErrorState& x0, double h, double a, double u_prev, double rate_max);
  // Solves the QP in H_, g_ with the bounds below; writes u_.
  void solve(double u_prev, double rate_max);
  void setBounds(double u_prev, double rate_max);
  bool feasible(const Eigen::VectorXd& u, double u_prev, double rate_max) const;
  // ADMM from a warm start; leaves its iterate in u_.
  void runAdmm();
  // K = H + sigma I + rho C'C, factored into llt_.
  void factorKkt(double rho);
  void warmStart();
  // One ADMM iteration; returns the primal and dual residuals.
  std::pair<double, double> admmStep(double rho);
  // OSQP's step adaptation from the ratio of the scaled residuals; refactors K when rho changes.
  void adaptRho(double primal, double dual, double* rho);
  // Clamps u_ step by step onto the box and rate constraints.
  void projectOntoConstraints(double u_prev, double rate_max);

  MpcParams params_;
  CommandHistory sent_;  // own commands with the limiter's result, for the delay and the disturbance
  MpcSolution solution_;
  int n_ = 0;
  // Preallocated problem data (size N or 2N).
  Eigen::MatrixXd h_, k_, g_state_;
  Eigen::VectorXd g_, u_, z_, y_, lo_, hi_, rhs_, tmp_, cu_, z_old_, v_, kappa_, u_max_, xt_, rel_, scaled_d_, scaled_psi_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  bool have_warm_ = false;
  bool have_model_ = false;
  double w_model_ = 0.0;  // rad/s, the model's yaw rate from the commands alone, at the estimate's time
  double bias_ = 0.0;     // rad/s, the low-passed yaw-rate disturbance
};

}  // namespace carbench::control
