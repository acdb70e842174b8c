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
    return Json::parse(R"({
      "car": {
        "geometry": {"wheel_radius_m": 0.098, "track_m": 0.37, "wheel_shape": "cylinder", "wheel_width_m": 0.06,
                     "chassis_length_m": 0.508, "chassis_width_m": 0.43, "chassis_height_m": 0.2,
                     "ground_clearance_m": 0.04, "caster_offset_m": 0.2, "caster_radius_m": 0.04},
        "mass": {"chassis_kg": 16.0, "wheel_kg": 0.5, "caster_kg": 0.2},
        "motor": {"tau_s": 0.05, "max_wheel_speed_mps": 2.0, "max_torque_nm": 8.0, "servo_gain": 3.0, "armature_kgm2": 0.002}
      },
      "sensors": {
        "lidar": {"rate_hz": 20, "beams": 720, "fov_rad": 4.71238898038469, "range_min_m": 0.1, "range_max_m": 25.0,
                  "mount": {"x_m": 0.12, "z_m": 0.2}}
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
