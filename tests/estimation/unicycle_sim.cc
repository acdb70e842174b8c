#include "estimation/unicycle_sim.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"
#include "core/random.h"
#include "estimation/kinematics.h"

namespace carbench::estimation::testing {
namespace {

struct Stamped {
  double delivery;
  std::int64_t seq;
  core::SensorMessage msg;
};

// Is step k (time k * step) a sample of a sensor at `rate_hz`?
bool due(std::int64_t k, double step_s, double rate_hz) {
  const auto period_steps = static_cast<std::int64_t>(std::llround(1.0 / (rate_hz * step_s)));
  return period_steps > 0 && k % period_steps == 0;
}

}  // namespace

CarNominal nominalCar() { return CarNominal{}; }

core::Pose2 SimRun::truthAt(double t) const {
  const auto i = static_cast<std::size_t>(std::clamp<long long>(std::llround(t / step_s), 0, static_cast<long long>(truth.size()) - 1));
  return truth[i];
}

double SimRun::unwrappedYawAt(double t) const {
  const auto i = static_cast<std::size_t>(
      std::clamp<long long>(std::llround(t / step_s), 0, static_cast<long long>(truth_yaw_unwrapped.size()) - 1));
  return truth_yaw_unwrapped[i];
}

SimRun simulate(const SimOptions& o, const Profile& profile) {
  SimRun run;
  run.step_s = o.step_s;
  core::RandomStream rng(o.seed, "unicycle_sim");
  std::vector<Stamped> out;
  std::int64_t seq = 0;
  auto emit = [&](double delivery, core::SensorMessage m) { out.push_back({delivery, seq++, std::move(m)}); };

  core::Pose2 pose = o.start;
  double yaw_unwrapped = o.start.yaw;
  std::array<double, 2> wheel_angle{0.0, 0.0};
  std::array<std::int64_t, 2> last_ticks{0, 0};
  bool first_encoder = true;
  double jp61_rate_lp = 0.0, jp61_angle = 0.0;
  double last_v = profile(0.0).first;
  const double ticks_per_rad = o.car.ticks_per_rev / (2.0 * core::kPi);

  const auto steps = static_cast<std::int64_t>(std::llround(o.duration_s / o.step_s));
  for (std::int64_t k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * o.step_s;
    const auto [v, w] = profile(t);
    run.truth.push_back(pose);
    run.truth_yaw_unwrapped.push_back(yaw_unwrapped);
    run.truth_v.push_back(v);
    run.truth_omega.push_back(w);

    // Sensors sample the state at t.
    if (o.encoders && due(k, o.step_s, o.encoder_rate_hz)) {
      core::WheelEncoders m;
      m.stamp = t;
      m.ticks_per_rev = o.car.ticks_per_rev;
      for (int i = 0; i < 2; ++i) {
        m.ticks[i] = static_cast<std::int64_t>(std::floor(wheel_angle[i] * ticks_per_rad));
        m.position[i] = static_cast<double>(m.ticks[i]) / ticks_per_rad;
        m.velocity[i] = first_encoder ? 0.0 : static_cast<double>(m.ticks[i] - last_ticks[i]) / ticks_per_rad * o.encoder_rate_hz;
        last_ticks[i] = m.ticks[i];
      }
      first_encoder = false;
      emit(t + o.encoder_latency_s, m);
    }
    if (o.imu && due(k, o.step_s, o.imu_rate_hz)) {
      core::Imu m;
      m.stamp = t;
      const double dv = (v - last_v) / o.step_s;
      m.angular_velocity = {o.gyro_noise_std * rng.normal(), o.gyro_noise_std * rng.normal(),
                            w + o.gyro_bias + o.gyro_noise_std * rng.normal()};
      m.linear_acceleration = {dv + o.accel_noise_std * rng.normal(), v * w + o.accel_noise_std * rng.normal(),
                               9.80665 + o.accel_noise_std * rng.normal()};
      m.angular_velocity_variance = o.gyro_noise_std * o.gyro_noise_std;
      m.linear_acceleration_variance = o.accel_noise_std * o.accel_noise_std;
      emit(t + o.imu_latency_s, m);
    }
    if (o.jp61 && due(k, o.step_s, o.jp61_rate_hz)) {
      const double noise = o.jp61_noise_std * rng.normal();
      if (!rng.bernoulli(o.jp61_failure_prob)) {
        core::YawAngle m;
        m.stamp = t;
        const auto degrees = static_cast<float>(core::radToDeg(jp61_angle + o.start.yaw + o.jp61_offset_rad + noise));
        m.yaw = core::degToRad(static_cast<double>(degrees));
        m.yaw_variance = o.jp61_noise_std * o.jp61_noise_std;
        emit(t + o.jp61_latency_s, m);
      }
    }
    if (o.truth && due(k, o.step_s, o.truth_rate_hz)) {
      core::GroundTruth m;
      m.stamp = t;
      m.pose = pose;
      m.position = {pose.x, pose.y, 0.0};
      m.linear_velocity = {v, 0.0, 0.0};
      m.angular_velocity = {0.0, 0.0, w};
      emit(t, m);
    }

    // Advance the true car over [t, t + step] with (v, w) held.
    const WheelSpeeds rim = wheelSpeedsFromTwist(v, w, o.car.track_m);
    wheel_angle[0] += rim.left_mps / o.car.left_radius_m * o.step_s;
    wheel_angle[1] += rim.right_mps / o.car.right_radius_m * o.step_s;
    pose = integrateArc(pose, v * o.step_s, w * o.step_s);
    yaw_unwrapped += w * o.step_s;
    const double a_lp = o.jp61_bandwidth_hz > 0.0 ? 1.0 - std::exp(-2.0 * core::kPi * o.jp61_bandwidth_hz * o.step_s) : 1.0;
    jp61_rate_lp += a_lp * (w - jp61_rate_lp);
    jp61_angle += jp61_rate_lp * o.step_s;
    last_v = v;
  }
  std::stable_sort(out.begin(), out.end(), [](const Stamped& a, const Stamped& b) {
    return a.delivery < b.delivery || (a.delivery == b.delivery && a.seq < b.seq);
  });
  for (auto& s : out) run.deliveries.push_back({s.delivery, std::move(s.msg)});
  return run;
}

void replay(const SimRun& run, Estimator& est, double probe_rate_hz,
            const std::function<void(double now, const core::Odometry& estimate)>& probe) {
  const double end = run.step_s * static_cast<double>(run.truth.size() - 1);
  std::size_t i = 0;
  const auto probes = static_cast<std::int64_t>(std::floor(end * probe_rate_hz + 1e-9));
  for (std::int64_t k = 0; k <= probes; ++k) {
    const double now = static_cast<double>(k) / probe_rate_hz;
    while (i < run.deliveries.size() && run.deliveries[i].time <= now + 1e-12) deliver(est, run.deliveries[i++].msg);
    if (probe) probe(now, est.estimate(now));
  }
}

core::Odometry replayToEnd(const SimRun& run, Estimator& est) {
  for (const auto& d : run.deliveries) deliver(est, d.msg);
  const double end = run.step_s * static_cast<double>(run.truth.size() - 1);
  return est.estimate(end);
}

}  // namespace carbench::estimation::testing
