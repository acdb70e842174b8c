// Car presets: a scenario (or a `--config` file) may write {"car": {"preset": "jackal", ...}}.
// The preset fills the car and its lidar; every key written next to it overrides the preset.
//   "smart_car"  the default small car (models/diffcar.xml): nothing changes.
//   "jackal"     the Clearpath Jackal as BARN's Gazebo models it (jackal_description): a skid
//                steer, 0.42 x 0.31 m chassis box on four 0.098 m wheels (0.458 x 0.416 m
//                overall), 0.262 m wheelbase, 0.376 m track (told x 1.5 as jackal_control's
//                wheel_separation_multiplier), 18.4 kg, up to 2 m/s, and its Hokuyo UST-10
//                (270 degrees, 720 beams, 30 m, 50 Hz, 1 mm noise) where BARN mounts it.
#pragma once

#include <string>
#include <vector>

#include "core/params.h"

namespace carbench::sim {

const std::vector<std::string>& carPresetNames();

// The preset's keys as a partial configuration {"car": {...}, "sensors": {"lidar": {...}}}.
core::Json carPreset(const std::string& name);

// Returns `config` with car.preset expanded (preset values under the file's own) and the
// "preset" key removed. Throws core::ConfigError naming `source` for an unknown preset.
core::Json applyCarPreset(const core::Json& config, const std::string& source);

}  // namespace carbench::sim
