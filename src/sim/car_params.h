// The car: physical parameters, calibration errors and the MJCF generated from them. Two drive
// types: "differential" (two drive wheels on one axle plus a front and a rear caster) and
// "skid_steer" (four wheels, front and rear per side, both wheels of a side driven by one motor
// through a rigid coupling, as the Clearpath Jackal: jackal_description's URDF notes "In
// reality, Jackal has only two motors, one per side"). models/diffcar.xml is exactly generateCarMjcf(CarParams{}, SensorMounts{}), which a
// test checks, so the shipped file and the code can never drift apart.
#pragma once

#include <string>

#include "core/params.h"

namespace carbench::sim {

using core::IntSpec;
using core::NumSpec;

struct GeometryParams {
  std::string drive = "differential";
  double wheel_radius_m = 0.0325;
  double track_m = 0.165;
  double track_multiplier = 1.0;
  double wheelbase_m = 0.13;
  std::string wheel_shape = "sphere";
  double wheel_width_m = 0.025;
  double chassis_length_m = 0.20;
  double chassis_width_m = 0.10;
  double chassis_height_m = 0.05;
  double ground_clearance_m = 0.015;
  double caster_offset_m = 0.075;
  double caster_radius_m = 0.0125;

  template <class V>
  void visit(V& v) {
    v.choice("drive", drive, {"differential", "skid_steer"}, "differential: two drive wheels on the axle plus front and rear casters; skid_steer: four wheels (front and rear per side, wheelbase_m apart), no casters, one motor and one encoder per side driving both wheels of its side, turning by scuffing");
    v.num("wheel_radius_m", wheel_radius_m, {.unit = "m", .min = 0.01, .max = 0.3, .doc = "nominal drive wheel radius (what the stack is told)"});
    v.num("track_m", track_m, {.unit = "m", .min = 0.05, .max = 1.0, .doc = "nominal distance between the left and right wheels' contact points (the physical track, plus calibration.track_error_m, is what the model is built with)"});
    v.num("track_multiplier", track_multiplier, {.unit = "", .min = 0.5, .max = 3.0, .doc = "the driver and the stack's odometry are told track_m x this (ROS diff_drive_controller's wheel_separation_multiplier); above 1 for a skid steer, whose wheels scuff in turns so that it turns slower than its wheel speeds say: jackal_control uses 1.5"});
    v.num("wheelbase_m", wheelbase_m, {.unit = "m", .min = 0.02, .max = 2.0, .doc = "skid_steer: distance between the front and rear wheel axles (base_link midway); unused by a differential car"});
    v.choice("wheel_shape", wheel_shape, {"sphere", "cylinder"}, "collision shape of the drive wheels; spheres are about 1.7x cheaper to simulate");
    v.num("wheel_width_m", wheel_width_m, {.unit = "m", .min = 0.005, .max = 0.2, .doc = "tyre width (cylinder wheels and visuals)"});
    v.num("chassis_length_m", chassis_length_m, {.unit = "m", .min = 0.05, .max = 2.0, .doc = "chassis box length (x)"});
    v.num("chassis_width_m", chassis_width_m, {.unit = "m", .min = 0.02, .max = 2.0, .doc = "chassis box width (y)"});
    v.num("chassis_height_m", chassis_height_m, {.unit = "m", .min = 0.01, .max = 1.0, .doc = "chassis box height (z)"});
    v.num("ground_clearance_m", ground_clearance_m, {.unit = "m", .min = 0.002, .max = 0.3, .doc = "floor to chassis bottom"});
    v.num("caster_offset_m", caster_offset_m, {.unit = "m", .min = 0.02, .max = 1.0, .doc = "distance of the front and rear casters from the axle"});
    v.num("caster_radius_m", caster_radius_m, {.unit = "m", .min = 0.002, .max = 0.2, .doc = "caster ball radius"});
  }
};

struct MassParams {
  double chassis_kg = 1.7;
  double wheel_kg = 0.1;
  double caster_kg = 0.05;
  double com_offset_x_m = 0.0;
  double com_offset_z_m = 0.0;
  double chassis_ixx_kgm2 = 0.0;
  double chassis_iyy_kgm2 = 0.0;
  double chassis_izz_kgm2 = 0.0;

  // The chassis has its own inertia (not the uniform box's) when all three moments are set.
  bool explicitInertia() const { return chassis_ixx_kgm2 > 0 && chassis_iyy_kgm2 > 0 && chassis_izz_kgm2 > 0; }

  template <class V>
  void visit(V& v) {
    v.num("chassis_kg", chassis_kg, {.unit = "kg", .min = 0.05, .max = 500, .doc = "chassis mass including battery, boards and sensors"});
    v.num("wheel_kg", wheel_kg, {.unit = "kg", .min = 0.005, .max = 20, .doc = "mass of one wheel"});
    v.num("caster_kg", caster_kg, {.unit = "kg", .min = 0.001, .max = 10, .doc = "mass of one caster (differential drive)"});
    v.num("com_offset_x_m", com_offset_x_m, {.unit = "m", .min = -0.5, .max = 0.5, .doc = "chassis centre of mass ahead (+) of the axle (with the box inertia the box moves with it)"});
    v.num("com_offset_z_m", com_offset_z_m, {.unit = "m", .min = -0.5, .max = 0.5, .doc = "with chassis_i*_kgm2 set: chassis centre of mass above (+) the box centre"});
    v.num("chassis_ixx_kgm2", chassis_ixx_kgm2, {.unit = "kg m^2", .min = 0.0, .max = 100, .doc = "chassis moment of inertia about x at its centre of mass; 0 (with iyy, izz): a uniform box of chassis_kg. When all three are set the chassis box stays centred on the axle and the casters' mass is not counted (give it in chassis_kg)"});
    v.num("chassis_iyy_kgm2", chassis_iyy_kgm2, {.unit = "kg m^2", .min = 0.0, .max = 100, .doc = "chassis moment of inertia about y (see chassis_ixx_kgm2)"});
    v.num("chassis_izz_kgm2", chassis_izz_kgm2, {.unit = "kg m^2", .min = 0.0, .max = 100, .doc = "chassis moment of inertia about z (see chassis_ixx_kgm2)"});
  }
};

// Tyre-floor contact. MuJoCo contact parameters; see README "Contact model" for the mapping
// from Gazebo's mu1/mu2/kp/kd.
struct TyreParams {
  double mu = 1.2;
  double torsional_m = 0.005;
  double rolling_m = 0.0002;
  int condim = 6;
  double stiffness = 20000.0;
  double damping = 250.0;

  template <class V>
  void visit(V& v) {
    v.num("mu", mu, {.unit = "", .min = 0.0, .max = 5.0, .doc = "sliding friction coefficient (Gazebo mu1 = mu2)"});
    v.num("torsional_m", torsional_m, {.unit = "m", .min = 0.0, .max = 0.1, .doc = "torsional friction (condim >= 4): resists spinning about the contact normal"});
    v.num("rolling_m", rolling_m, {.unit = "m", .min = 0.0, .max = 0.05, .doc = "rolling resistance (condim 6)"});
    v.integer("condim", condim, {.unit = "", .min = 3, .max = 6, .doc = "contact dimensionality: 3 sliding, 4 + torsional, 6 + rolling"});
    v.num("stiffness", stiffness, {.unit = "1/s^2", .min = 10.0, .max = 1e7, .doc = "contact stiffness, MuJoCo direct solref (-stiffness, -damping): Gazebo kp / effective mass"});
    v.num("damping", damping, {.unit = "1/s", .min = 0.0, .max = 1e5, .doc = "contact damping: Gazebo kd / effective mass"});
  }
};

// First-order lag on wheel speed plus saturation: the small DC gear motor and its driver.
// The target wheel speed passes a first-order filter (tau_s); a speed loop turns the error
// between that lagged target and the wheel's speed into torque, clipped at max_torque_nm.
// MotorModel computes it explicitly each physics step (see motor.h for why not MuJoCo's
// own velocity servo).
struct MotorParams {
  double tau_s = 0.08;
  double max_wheel_speed_mps = 0.8;
  double max_torque_nm = 0.15;
  double servo_gain = 0.5;
  double armature_kgm2 = 0.0005;
  double joint_damping = 0.0;

  template <class V>
  void visit(V& v) {
    v.num("tau_s", tau_s, {.unit = "s", .min = 0.002, .max = 2.0, .doc = "wheel speed time constant (first-order lag of the target)"});
    v.num("max_wheel_speed_mps", max_wheel_speed_mps, {.unit = "m/s", .min = 0.05, .max = 10.0, .doc = "wheel surface speed at full PWM; targets saturate here"});
    v.num("max_torque_nm", max_torque_nm, {.unit = "N m", .min = 0.001, .max = 100.0, .doc = "torque limit of one motor at the wheel"});
    v.num("servo_gain", servo_gain, {.unit = "N m s/rad", .min = 0.001, .max = 10.0, .doc = "speed-loop gain: torque per rad/s of error between the lagged target and the wheel"});
    v.num("armature_kgm2", armature_kgm2, {.unit = "kg m^2", .min = 1e-6, .max = 1.0, .doc = "rotor inertia reflected through the gearbox"});
    v.num("joint_damping", joint_damping, {.unit = "N m s/rad", .min = 0.0, .max = 10.0, .doc = "viscous friction of the gearbox"});
  }
};

// How the true car differs from the nominal geometry the stack is told.
struct CalibrationParams {
  double left_radius_error_m = 0.0;
  double right_radius_error_m = 0.0;
  double track_error_m = 0.0;

  template <class V>
  void visit(V& v) {
    v.num("left_radius_error_m", left_radius_error_m, {.unit = "m", .min = -0.005, .max = 0.005, .doc = "true left wheel radius minus nominal"});
    v.num("right_radius_error_m", right_radius_error_m, {.unit = "m", .min = -0.005, .max = 0.005, .doc = "true right wheel radius minus nominal"});
    v.num("track_error_m", track_error_m, {.unit = "m", .min = -0.02, .max = 0.02, .doc = "true track minus nominal"});
  }
};

struct CarParams {
  std::string urdf;
  std::string urdf_left_joint = "wheel_left_joint";
  std::string urdf_right_joint = "wheel_right_joint";
  GeometryParams geometry;
  MassParams mass;
  TyreParams tyre;
  MotorParams motor;
  CalibrationParams calibration;

  template <class V>
  void visit(V& v) {
    v.text("urdf", urdf, "if set: the car comes from this URDF (sim/urdf_import.h; relative paths also from the data folder); geometry, mass and tyre then come from the file, motor from here; set geometry.wheel_radius_m / track_m to what `carbench import-urdf` prints so the stack is told the right nominal geometry");
    v.text("urdf_left_joint", urdf_left_joint, "URDF joint of the left drive wheel");
    v.text("urdf_right_joint", urdf_right_joint, "URDF joint of the right drive wheel");
    v.section("geometry", geometry);
    v.section("mass", mass);
    v.section("tyre", tyre);
    v.section("motor", motor);
    v.section("calibration", calibration);
  }

  double trueLeftRadius() const { return geometry.wheel_radius_m + calibration.left_radius_error_m; }
  double trueRightRadius() const { return geometry.wheel_radius_m + calibration.right_radius_error_m; }
  double trueTrack() const { return geometry.track_m + calibration.track_error_m; }
  // The track the driver and the stack's odometry use: track_m x track_multiplier.
  double nominalTrack() const { return geometry.track_m * geometry.track_multiplier; }
  bool skidSteer() const { return geometry.drive == "skid_steer"; }
  // Wheel speed limit in rad/s for the nominal radius (what the driver board enforces).
  double maxWheelSpeedRadps() const { return motor.max_wheel_speed_mps / geometry.wheel_radius_m; }
  double totalMassKg() const;

  // Throws core::ConfigError when fields contradict each other (e.g. casters that do not
  // reach the floor). `source` names the file in the message.
  void validate(const std::string& source) const;
};

// Pose of a sensor on base_link (the middle of the drive axle), REP-103 axes.
struct MountParams {
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;

  template <class V>
  void visit(V& v) {
    v.num("x_m", x_m, {.unit = "m", .min = -2, .max = 2, .doc = "forward of the axle centre"});
    v.num("y_m", y_m, {.unit = "m", .min = -2, .max = 2, .doc = "left of the axle centre"});
    v.num("z_m", z_m, {.unit = "m", .min = -0.5, .max = 2, .doc = "above the axle centre"});
    v.num("roll_rad", roll_rad, {.unit = "rad", .min = -3.2, .max = 3.2, .doc = "roll about x"});
    v.num("pitch_rad", pitch_rad, {.unit = "rad", .min = -1.6, .max = 1.6, .doc = "pitch about y (positive looks down)"});
    v.num("yaw_rad", yaw_rad, {.unit = "rad", .min = -3.2, .max = 3.2, .doc = "yaw about z"});
  }
};

struct SensorMounts {
  MountParams lidar{0.03, 0.0, 0.09, 0.0, 0.0, 0.0};
  MountParams imu{-0.02, 0.0, 0.02, 0.0, 0.0, 0.0};
  MountParams jp61{-0.04, 0.0, 0.02, 0.0, 0.0, 0.0};
};

// The car as a self-contained MJCF document (no floor, no options), body "base_link".
std::string generateCarMjcf(const CarParams& car, const SensorMounts& mounts);

// The MJCF <sensor> block of every car model (generated or imported from a URDF): a gyro and
// an accelerometer at each of the imu and jp61 sites.
inline constexpr const char* kCarSensorsMjcf = R"(  <sensor>
    <gyro name="imu_gyro" site="imu"/>
    <accelerometer name="imu_accel" site="imu"/>
    <gyro name="jp61_gyro" site="jp61"/>
    <accelerometer name="jp61_accel" site="jp61"/>
  </sensor>
)";

}  // namespace carbench::sim
