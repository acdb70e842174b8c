#include "sim/car_presets.h"

#include <fmt/format.h>

#include "core/error.h"

namespace carbench::sim {

const std::vector<std::string>& carPresetNames() {
  static const std::vector<std::string> names = {"smart_car", "jackal"};
  return names;
}

core::Json carPreset(const std::string& name) {
  using core::Json;
  if (name == "smart_car") return Json::object();
  if (name == "jackal") {
    // Sources (Clearpath's jackal packages, as BARN runs them in Gazebo):
    //  jackal_description/urdf/jackal.urdf.xacro: wheelbase 0.262, track 0.37559, wheels r 0.098 x
    //    0.040 (0.477 kg, Gazebo mu1 = mu2 = 0.5), chassis box 0.420 x 0.310 x 0.184 whose bottom is
    //    0.0345 below the wheel axles (0.0635 m ground clearance), 16.523 kg with its centre of mass
    //    at (0.012, 0.002, 0.067) m of chassis_link and ixx 0.3136, iyy 0.3922, izz 0.4485 kg m^2
    //    (the small products of inertia are dropped). Collision footprint 0.458 x 0.416 m.
    //  jackal_control/config/control.yaml: diff_drive_controller on both wheels of a side,
    //    wheel_separation_multiplier 1.5 (the real robot), max 2.0 m/s. This model scuffs more
    //    than the real one: its effective track is 1.76-1.96 x (README, "Skid steer and the
    //    Jackal"), so it is told 1.9, its calibrated value, as a user calibrates their robot; with
    //    1.5 its DWA's arcs turn tighter than the car does (BARN worlds 0-99 x 3 seeds, lidar only:
    //    collisions 0.030 with 1.5, 0.010 with 1.9).
    //  jackal_description/urdf/accessories/hokuyo_ust10.urdf.xacro: 720 samples over +-2.35619 rad,
    //    0.1-30 m, 50 Hz, Gaussian noise stddev 0.001 m; focal point 0.0474 m above its bracket.
    //  BARN's run.py: JACKAL_LASER_MODEL=ust10 on the front mount (0.12 m ahead of the chassis
    //    centre, on top of the chassis) with JACKAL_LASER_OFFSET "-0.065 0 0.01": the laser sits at
    //    (0.055, 0, 0.2414) m of chassis_link, i.e. 0.2069 m above the axles. Its imu_link is at
    //    chassis_link's origin, 0.0345 m below the axles.
    return Json::parse(R"({
      "car": {
        "geometry": {"drive": "skid_steer", "wheel_radius_m": 0.098, "track_m": 0.37559, "track_multiplier": 1.9,
                     "wheelbase_m": 0.262, "wheel_shape": "cylinder", "wheel_width_m": 0.04,
                     "chassis_length_m": 0.42, "chassis_width_m": 0.31, "chassis_height_m": 0.184,
                     "ground_clearance_m": 0.0635},
        "mass": {"chassis_kg": 16.523, "wheel_kg": 0.477, "com_offset_x_m": 0.012, "com_offset_z_m": -0.025,
                 "chassis_ixx_kgm2": 0.3136, "chassis_iyy_kgm2": 0.3922, "chassis_izz_kgm2": 0.4485},
        "tyre": {"mu": 0.5},
        "motor": {"tau_s": 0.05, "max_wheel_speed_mps": 2.0, "max_torque_nm": 8.0, "servo_gain": 8.0, "armature_kgm2": 0.002}
      },
      "sensors": {
        "lidar": {"rate_hz": 50, "beams": 720, "fov_rad": 4.71238898038469, "range_min_m": 0.1, "range_max_m": 30.0,
                  "noise_std_m": 0.001, "mount": {"x_m": 0.055, "z_m": 0.2069}},
        "imu": {"mount": {"x_m": 0.0, "z_m": -0.0345}}
      }
    })");
  }
  throw core::ConfigError("unknown car preset " + name);
}

core::Json applyCarPreset(const core::Json& config, const std::string& source) {
  if (!config.is_object()) return config;
  auto car = config.find("car");
  if (car == config.end() || !car->is_object() || !car->contains("preset")) return config;
  const core::Json& p = (*car)["preset"];
  std::string name = p.is_string() ? p.get<std::string>() : "";
  bool known = false;
  for (const auto& n : carPresetNames()) known = known || n == name;
  if (!known) {
    throw core::ConfigError(fmt::format("{}: car.preset = {} is not one of: {}", source, p.dump(), fmt::join(carPresetNames(), ", ")));
  }
  core::Json out = carPreset(name);
  core::Json user = config;
  user["car"].erase("preset");
  out.merge_patch(user);
  return out;
}

}  // namespace carbench::sim
