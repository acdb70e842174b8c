// Car presets: a scenario (or a `--config` file) may write {"car": {"preset": "jackal", ...}}.
// The preset fills the car and its lidar; every key written next to it overrides the preset.
//   "smart_car"  the default small car (models/diffcar.xml): nothing changes.
//   "jackal"     a Clearpath Jackal-sized car as the BARN benchmark uses: 0.508 x 0.430 m
//                footprint (wheels inside it), 0.098 m wheels on a 0.37 m track, 17 kg, up to
//                2 m/s, and a 2D lidar like its Hokuyo UST-10: 270 degrees, 720 beams, 25 m.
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
