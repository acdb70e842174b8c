#include "sim/simulator.h"

#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "sim/car_presets.h"

namespace carbench::sim {
namespace {

int sensorAdr(const mjModel* m, const char* name) {
  return m->sensor_adr[requireId(m, mjOBJ_SENSOR, name, "car model")];
}

void checkRate(const SensorTiming& t, const std::string& name, double physics_rate, const std::string& source) {
  if (t.enabled && t.rate_hz > physics_rate + 1e-9) {
    throw core::ConfigError(fmt::format("{}: {}.rate_hz = {} exceeds the physics rate {} Hz (1 / world.physics.timestep_s)",
                                        source, name, t.rate_hz, physics_rate));
  }
}

}  // namespace

void validateSimParams(const SimParams& params, const std::string& source, const std::string& prefix) {
  const double physics_rate = 1.0 / params.physics.timestep_s;
  checkRate(params.encoders.timing, prefix + "encoders", physics_rate, source);
  checkRate(params.imu.timing, prefix + "imu", physics_rate, source);
  checkRate(params.jp61.timing, prefix + "jp61", physics_rate, source);
  checkRate(params.lidar.timing, prefix + "lidar", physics_rate, source);
  checkRate(params.ground_truth.timing, prefix + "ground_truth", physics_rate, source);
  params.car.validate(source);
  try {
    if (isGeneratedWorld(params.world.file)) generateWorld(params.world.file, params.world.generator, source);
    else resolveWorldFile(params.world.file);
  } catch (const core::ConfigError& e) {
    throw core::ConfigError(fmt::format("{}: {}", source, e.what()));
  }
}

SimParams readSimParams(const core::Json* object, const std::string& source) {
  if (object == nullptr) return core::readParams<SimParams>(object, source);
  const core::Json expanded = applyCarPreset(*object, source);  // car.preset
  return core::readParams<SimParams>(&expanded, source);
}

// The planar pose of site `site` in body `body`'s frame, from the positions mj_forward computed.
static core::Pose2 siteInBody(const mjData* d, int site, int body) {
  const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> rb(d->xmat + 9 * body), rs(d->site_xmat + 9 * site);
  const Eigen::Vector3d p = rb.transpose() * (Eigen::Vector3d(d->site_xpos + 3 * site) - Eigen::Vector3d(d->xpos + 3 * body));
  const Eigen::Matrix3d r = rb.transpose() * rs;
  return {p.x(), p.y(), std::atan2(r(1, 0), r(0, 0))};
}

Simulator::Simulator(const SimParams& params, std::uint64_t seed, const std::string& source)
    : params_((validateSimParams(params, source), params)),
      model_(composeModel(params.physics, params.world, params.car, params.mounts(), source)),
      data_(mj_makeData(model_.get())),
      dt_(core::toNanos(params.physics.timestep_s)),
      driver_(params.driver, params.car.geometry.wheel_radius_m, params.car.nominalTrack(),
              params.car.maxWheelSpeedRadps()),
      motor_model_(params.car.motor),
      encoders_(params.encoders, seed),
      imu_(params.imu, seed),
      jp61_(params.jp61, seed),
      lidar_(params.lidar, model_.get(), seed),
      encoder_schedule_(params.encoders.timing.schedule()),
      imu_schedule_(params.imu.timing.schedule()),
      jp61_schedule_(params.jp61.timing.schedule()),
      truth_schedule_(params.ground_truth.timing.schedule()) {
  const mjModel* m = model_.get();
  base_body_ = requireId(m, mjOBJ_BODY, "base_link", source);
  const int root = requireId(m, mjOBJ_JOINT, "root", source);
  base_qpos_ = m->jnt_qposadr[root];
  base_dof_ = m->jnt_dofadr[root];
  const char* wheels[2] = {"wheel_left", "wheel_right"};
  const char* motors[2] = {"motor_left", "motor_right"};
  for (int w = 0; w < 2; ++w) {
    const int j = requireId(m, mjOBJ_JOINT, wheels[w], source);
    wheel_qpos_[w] = m->jnt_qposadr[j];
    wheel_dof_[w] = m->jnt_dofadr[j];
    motor_[w] = requireId(m, mjOBJ_ACTUATOR, motors[w], source);
  }
  car_geom_.resize(m->ngeom);
  floor_geom_.resize(m->ngeom);
  for (int g = 0; g < m->ngeom; ++g) {
    car_geom_[g] = m->body_rootid[m->geom_bodyid[g]] == base_body_;
    const char* name = mj_id2name(m, mjOBJ_GEOM, g);
    floor_geom_[g] = m->geom_type[g] == mjGEOM_PLANE || m->geom_type[g] == mjGEOM_HFIELD ||
                     (name != nullptr && std::string_view(name).starts_with("floor"));
  }
  imu_gyro_adr_ = sensorAdr(m, "imu_gyro");
  imu_accel_adr_ = sensorAdr(m, "imu_accel");
  jp61_gyro_adr_ = sensorAdr(m, "jp61_gyro");
  jp61_accel_adr_ = sensorAdr(m, "jp61_accel");

  // Start pose: base_link at its nominal axle height above z = 0.
  mjData* d = data_.get();
  d->qpos[base_qpos_ + 0] = params.world.start_x_m;
  d->qpos[base_qpos_ + 1] = params.world.start_y_m;
  d->qpos[base_qpos_ + 2] = params.car.geometry.wheel_radius_m;
  d->qpos[base_qpos_ + 3] = std::cos(params.world.start_yaw_rad / 2);
  d->qpos[base_qpos_ + 4] = 0.0;
  d->qpos[base_qpos_ + 5] = 0.0;
  d->qpos[base_qpos_ + 6] = std::sin(params.world.start_yaw_rad / 2);
  mj_forward(m, d);
  culler_ = StaticContactCuller(model_.get(), d, base_body_, base_qpos_);
  model_lidar_mount_ = siteInBody(d, requireId(m, mjOBJ_SITE, "lidar", source), base_body_);
}

core::Pose2 Simulator::lidarMount() const {
  if (params_.car.urdf.empty()) {
    const auto& mount = params_.lidar.mount;
    return {mount.x_m, mount.y_m, mount.yaw_rad};
  }
  return model_lidar_mount_;
}

void Simulator::publish(const core::Twist& cmd) {
  core::Twist c = cmd;
  c.stamp = std::max(c.stamp, time());
  driver_.publish(c);
}

void Simulator::setWheelTargets(const WheelTargets& t) { targets_ = t; }

std::array<double, 2> Simulator::wheelAngles() const {
  return {data_->qpos[wheel_qpos_[0]], data_->qpos[wheel_qpos_[1]]};
}

std::array<double, 2> Simulator::wheelSpeeds() const {
  return {data_->qvel[wheel_dof_[0]], data_->qvel[wheel_dof_[1]]};
}

int Simulator::obstacleContacts() const {
  int n = 0;
  const mjData* d = data_.get();
  for (int i = 0; i < d->ncon; ++i) {
    const int g1 = d->contact[i].geom1, g2 = d->contact[i].geom2;
    const bool car1 = car_geom_[g1], car2 = car_geom_[g2];
    if (car1 == car2) continue;
    n += floor_geom_[car1 ? g2 : g1] ? 0 : 1;
  }
  return n;
}

bool Simulator::motorSaturated() const {
  const double limit = 0.999 * params_.car.motor.max_torque_nm;
  return std::abs(data_->ctrl[motor_[0]]) >= limit || std::abs(data_->ctrl[motor_[1]]) >= limit;
}

void Simulator::deliverLater(core::Nanos stamp, double latency_s, core::SensorMessage msg) {
  outbox_.push(Pending{stamp + core::toNanos(latency_s), seq_++, std::move(msg)});
}

core::GroundTruth Simulator::truth() const {
  const mjData* d = data_.get();
  core::GroundTruth gt;
  gt.stamp = time();
  const mjtNum* q = d->qpos + base_qpos_;
  gt.position = {q[0], q[1], q[2]};
  gt.orientation = Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized();
  const Eigen::Matrix3d R = gt.orientation.toRotationMatrix();
  gt.pose = {q[0], q[1], std::atan2(R(1, 0), R(0, 0))};
  const mjtNum* v = d->qvel + base_dof_;
  gt.linear_velocity = R.transpose() * Eigen::Vector3d(v[0], v[1], v[2]);
  gt.angular_velocity = {v[3], v[4], v[5]};
  gt.wheel_speed = wheelSpeeds();
  return gt;
}

void Simulator::step() {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  const double t = time();
  culler_.update(model_.get(), d);  // before the collision detection in mj_step1
  // MuJoCo's sensors only when something reads them at this step: the JP61 integrates at every
  // step, the IMU samples at its rate. Nothing else reads sensordata, so skipping is exact.
  const bool imu_due = params_.imu.timing.enabled && imu_schedule_.due(now_);
  setMujocoSensors(params_.jp61.timing.enabled || imu_due);
  mj_step1(m, d);  // positions, velocities and their sensors at `now_`
  contacts_.record(obstacleContacts());  // mj_step1 ran the collision detection: checked at the physics rate

  if (auto targets = driver_.update(now_)) setWheelTargets(*targets);
  if (params_.encoders.timing.enabled && encoder_schedule_.due(now_)) {
    encoder_schedule_.advance();
    deliverLater(now_, params_.encoders.timing.latency_s, encoders_.sample(t, wheelAngles()));
  }
  if (params_.ground_truth.timing.enabled && truth_schedule_.due(now_)) {
    truth_schedule_.advance();
    deliverLater(now_, params_.ground_truth.timing.latency_s, truth());
  }
  if (params_.jp61.timing.enabled && jp61_schedule_.due(now_)) {
    jp61_schedule_.advance();
    if (auto yaw = jp61_.read(t)) deliverLater(now_, params_.jp61.timing.latency_s, *yaw);
  }
  if (params_.lidar.timing.enabled) {
    if (auto scan = lidar_.step(m, d, now_, dt_)) {
      const core::Nanos stamp = core::toNanos(scan->stamp);
      deliverLater(stamp, lidar_.deliveryDelay(), std::move(*scan));
    }
  }

  const auto torque = motor_model_.torque(targets_.speed, wheelSpeeds(), params_.physics.timestep_s);
  for (int w = 0; w < 2; ++w) d->ctrl[motor_[w]] = torque[w];

  mj_step2(m, d);  // accelerations (and acceleration sensors) at `now_`, then integrate

  const mjtNum* s = d->sensordata;
  if (params_.jp61.timing.enabled) {
    jp61_.integrate(s[jp61_gyro_adr_ + 2],
                    Eigen::Vector3d(s[jp61_accel_adr_], s[jp61_accel_adr_ + 1], s[jp61_accel_adr_ + 2]),
                    params_.physics.timestep_s);
  }
  if (imu_due) {
    imu_schedule_.advance();
    const Eigen::Vector3d w(s[imu_gyro_adr_], s[imu_gyro_adr_ + 1], s[imu_gyro_adr_ + 2]);
    const Eigen::Vector3d f(s[imu_accel_adr_], s[imu_accel_adr_ + 1], s[imu_accel_adr_ + 2]);
    deliverLater(now_, params_.imu.timing.latency_s, imu_.sample(t, w, f));
  }
  now_ += dt_;
  checkHealth();
}

void Simulator::setMujocoSensors(bool on) {
  int& flags = model_->opt.disableflags;
  flags = on ? (flags & ~mjDSBL_SENSOR) : (flags | mjDSBL_SENSOR);
}

void Simulator::checkHealth() const {
  const mjData* d = data_.get();
  if (d->warning[mjWARN_BADQACC].number > 0 || d->warning[mjWARN_BADQVEL].number > 0 ||
      d->warning[mjWARN_BADQPOS].number > 0) {
    throw core::SimulationError(fmt::format("physics diverged at t = {:.3f} s: {}", time(), fmt::join(dataWarnings(d), "; ")));
  }
  const mjtNum* q = d->qpos + base_qpos_;
  for (int i = 0; i < 7; ++i) {
    if (!std::isfinite(q[i])) throw core::SimulationError(fmt::format("car state is not finite at t = {:.3f} s", time()));
  }
  if (q[2] < -0.5) throw core::SimulationError(fmt::format("the car left the world (fell to z = {:.2f} m) at t = {:.3f} s", q[2], time()));
  const double up_z = d->xmat[9 * base_body_ + 8];
  if (up_z < 0.3) throw core::SimulationError(fmt::format("the car tipped over at t = {:.3f} s", time()));
}

void Simulator::advance(double seconds) {
  const core::Nanos end = now_ + core::toNanos(seconds);
  while (now_ < end) step();
}

std::vector<core::SensorMessage> Simulator::takeDelivered() {
  std::vector<core::SensorMessage> out;
  takeDelivered(out);
  return out;
}

void Simulator::takeDelivered(std::vector<core::SensorMessage>& out) {
  out.clear();
  while (!outbox_.empty() && outbox_.top().deliver <= now_) {
    // top() is const only to protect the heap order, which pop() discards anyway.
    out.push_back(std::move(const_cast<Pending&>(outbox_.top()).msg));
    outbox_.pop();
  }
}

}  // namespace carbench::sim
