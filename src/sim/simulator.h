// The simulated car in its world: MuJoCo physics at a fixed step, the driver, and every sensor
// as a periodic task with its own rate, phase and latency. Messages come out in delivery
// order through takeDelivered(); commands go in through publish(). Deterministic: the same
// (params, seed) give bit-identical message streams.
#pragma once

#include <cstdint>
#include <optional>
#include <queue>
#include <string>
#include <vector>

#include "core/messages.h"
#include "core/params.h"
#include "core/time.h"
#include "sim/car_params.h"
#include "sim/contact_counter.h"
#include "sim/driver.h"
#include "sim/encoders.h"
#include "sim/imu.h"
#include "sim/jp61.h"
#include "sim/lidar.h"
#include "sim/motor.h"
#include "sim/mujoco_util.h"
#include "sim/sensor_timing.h"
#include "sim/static_contact_culling.h"
#include "sim/world.h"

namespace carbench::sim {

struct GroundTruthParams {
  SensorTiming timing{true, 100.0, 0.0, 0.0};
  template <class V>
  void visit(V& v) {
    timing.visit(v);
  }
};

struct SimParams;

// The "world" object: world parameters with the physics options nested as "physics".
struct WorldSection {
  SimParams* p;
  template <class V>
  void visit(V& v);
};

// The "sensors" object: one section per sensor.
struct SensorsSection {
  SimParams* p;
  template <class V>
  void visit(V& v);
};

// Keys as in a scenario file: world (+ world.physics), car, driver, sensors.<name>.
struct SimParams {
  PhysicsParams physics;
  WorldParams world;
  CarParams car;
  DriverParams driver;
  EncoderParams encoders;
  ImuParams imu;
  Jp61Params jp61;
  LidarParams lidar;
  GroundTruthParams ground_truth;

  template <class V>
  void visit(V& v) {
    WorldSection w{this};
    v.section("world", w);
    v.section("car", car);
    v.section("driver", driver);
    SensorsSection sensors{this};
    v.section("sensors", sensors);
  }

  SensorMounts mounts() const { return {lidar.mount, imu.mount, jp61.mount}; }
};

class Simulator {
 public:
  // `source` names the configuration in error messages (a file name, "--set", ...).
  Simulator(const SimParams& params, std::uint64_t seed, const std::string& source = "simulation parameters");

  // A velocity command published now by the stack.
  void publish(const core::Twist& cmd);
  // Advances one physics step, running every task due at the current time.
  void step();
  // Steps until at least `seconds` more of simulated time have passed.
  void advance(double seconds);

  core::Nanos now() const { return now_; }
  double time() const { return core::toSeconds(now_); }
  core::Nanos timestep() const { return dt_; }

  // Messages whose delivery time has come, oldest delivery first.
  std::vector<core::SensorMessage> takeDelivered();
  // The same into `out` (cleared first): a loop that keeps `out` allocates nothing per step.
  void takeDelivered(std::vector<core::SensorMessage>& out);
  // The true state now (for scoring; never for the stack).
  core::GroundTruth truth() const;

  const mjModel* model() const { return model_.get(); }
  const mjData* data() const { return data_.get(); }
  mjData* mutableData() { return data_.get(); }
  const SimParams& params() const { return params_; }
  const Driver& driver() const { return driver_; }
  const MotorModel& motor() const { return motor_model_; }
  const Jp61Model& jp61() const { return jp61_; }
  LidarSensor& lidar() { return lidar_; }
  // Sets the motors' wheel-speed targets directly, bypassing the driver (motor tests).
  void setWheelTargets(const WheelTargets& t);
  std::array<double, 2> wheelAngles() const;
  // The lidar's planar pose on the car that the stack is told (x, y, yaw in base_link): the
  // configured sensors.lidar.mount for carbench's car (whose model is built from it), the model's
  // lidar site — the URDF's lidar link — for a URDF car, so model and stack agree.
  core::Pose2 lidarMount() const;
  // Contacts of the car with anything but the floor (walls, obstacles) right now.
  int obstacleContacts() const;
  // The contacts checked at every physics step since the previous call: the most at any step,
  // and how many periods of contact began (a contact shorter than the caller's period is seen).
  using ContactSummary = ContactCounter::Summary;
  ContactSummary takeContacts() { return contacts_.take(); }
  // True when either motor's torque command is at its limit (within 0.1 %) right now.
  bool motorSaturated() const;
  // Stops switching far static geoms off (StaticContactCuller): the run must not change, and
  // the tests that prove it compare with this.
  void disableContactCulling() { culler_.disable(model_.get()); }
  const StaticContactCuller& contactCuller() const { return culler_; }
  std::array<double, 2> wheelSpeeds() const;

 private:
  struct Pending {
    core::Nanos deliver;
    std::uint64_t seq;
    core::SensorMessage msg;
    bool operator>(const Pending& o) const { return deliver != o.deliver ? deliver > o.deliver : seq > o.seq; }
  };
  void deliverLater(core::Nanos stamp, double latency_s, core::SensorMessage msg);
  void checkHealth() const;
  void setMujocoSensors(bool on);

  SimParams params_;
  ModelPtr model_;
  DataPtr data_;
  core::Nanos now_ = 0;
  core::Nanos dt_;
  Driver driver_;
  MotorModel motor_model_;
  WheelTargets targets_;
  EncoderModel encoders_;
  ImuModel imu_;
  Jp61Model jp61_;
  LidarSensor lidar_;
  core::PeriodicSchedule encoder_schedule_, imu_schedule_, jp61_schedule_, truth_schedule_;
  int base_body_, base_qpos_, base_dof_;
  std::array<int, 2> wheel_qpos_{}, wheel_dof_{}, motor_{};
  std::vector<bool> car_geom_, floor_geom_;
  ContactCounter contacts_;  // obstacleContacts() at every physics step
  core::Pose2 model_lidar_mount_;  // the lidar site in base_link, at the start
  int imu_gyro_adr_, imu_accel_adr_, jp61_gyro_adr_, jp61_accel_adr_;
  StaticContactCuller culler_;  // after mj_forward in the constructor
  std::priority_queue<Pending, std::vector<Pending>, std::greater<>> outbox_;
  std::uint64_t seq_ = 0;
};

// Checks what the per-struct ranges cannot: sensor rates against the physics rate, the
// world file's existence, the car's geometry. `sensor_prefix` is how the sensor sections are
// named in messages. Throws core::ConfigError.
void validateSimParams(const SimParams& params, const std::string& source, const std::string& sensor_prefix = "sensors.");

template <class V>
void WorldSection::visit(V& v) {
  p->world.visit(v);
  v.section("physics", p->physics);
}

template <class V>
void SensorsSection::visit(V& v) {
  v.section("encoders", p->encoders);
  v.section("imu", p->imu);
  v.section("jp61", p->jp61);
  v.section("lidar", p->lidar);
  v.section("ground_truth", p->ground_truth);
}

// Reads SimParams from a JSON object, with errors naming `source`.
SimParams readSimParams(const core::Json* object, const std::string& source);

}  // namespace carbench::sim
