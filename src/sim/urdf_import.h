// URDF cars: a URDF (plain or xacro-expanded, with Gazebo <gazebo> tags) becomes a carbench car
// MJCF with the same contract as generateCarMjcf: a free body "base_link" (the URDF's root
// link), hinge joints "wheel_left" / "wheel_right" (positive = forward), motors "motor_left" /
// "motor_right", sites "lidar", "imu", "jp61" and the gyro / accelerometer sensors.
//
// Mapping (urdfdom parses the model; tinyxml2 reads the <gazebo> tags urdfdom skips):
//   link + inertial          -> body with <inertial> (mass, origin, full inertia)
//   joint continuous/revolute-> hinge (axis in the child frame; limits for revolute);
//         prismatic          -> slide; fixed -> the child body without a joint
//   collision box/cylinder/sphere -> geom of that type; mesh -> assimp-converted STL beside the
//                               model (scale, DAE unit and up axis applied; MuJoCo convex-hulls it)
//   visual                   -> not imported (MuJoCo draws the collision geoms)
//   the two drive wheel joints (names configurable) -> wheel_left / wheel_right, motors on them;
//                               their collision geoms get the tyre contact (condim 6, priority 1)
//   every other collision geom -> frictionless (condim 1, priority 4), like carbench's casters
//   <gazebo reference="WHEEL_LINK"> mu1, mu2 -> tyre friction min(mu1, mu2) (MuJoCo is isotropic)
//                                    kp, kd  -> solref (-kp / m_eff, -kd / m_eff), m_eff = mass / 4
//   <plugin> wheelSeparation / wheel_separation, wheelDiameter / wheel_diameter -> reported
//                               geometry (else: from the joint origins and the wheel radius)
//   lidar link (base_scan, laser, ...) -> site "lidar"; imu link -> sites "imu" and "jp61"
//   all car geoms -> group 1 (the lidar ignores the car)
// Errors (unreadable URDF, missing wheel joint, mesh not found or unreadable) throw
// core::ConfigError naming the file and the element.
#pragma once

#include <string>
#include <vector>

#include "sim/car_params.h"

namespace carbench::sim {

struct UrdfImportOptions {
  std::string left_wheel_joint = "wheel_left_joint";
  std::string right_wheel_joint = "wheel_right_joint";
  std::vector<std::string> lidar_links = {"base_scan", "laser", "laser_link", "lidar_link", "lidar"};
  std::vector<std::string> imu_links = {"imu_link", "imu"};
  // Folder for converted meshes; MJCF mesh paths are written relative to `model_dir` when it is
  // set (a model file written there), else absolute.
  std::string mesh_dir;
  std::string model_dir;
};

struct UrdfCar {
  std::string mjcf;
  std::string name;
  double wheel_radius_m = 0.0;
  double track_m = 0.0;
  double mass_kg = 0.0;
  double tyre_mu = 0.0;
  double tyre_stiffness = 0.0;
  double tyre_damping = 0.0;
  std::vector<std::string> meshes;  // files written
  std::vector<std::string> notes;   // what was mapped how, and what was ignored
};

// `car` supplies what a URDF does not say: motor (torque limit, armature, damping) and the tyre
// contact when the URDF has no Gazebo tags.
UrdfCar importUrdf(const std::string& urdf_file, const CarParams& car, const UrdfImportOptions& options);

}  // namespace carbench::sim
