// robot_localization-style sensor masks: 15 booleans saying which fields of a sensor's
// message a filter fuses, in robot_localization's order
//   x, y, z, roll, pitch, yaw, vx, vy, vz, vroll, vpitch, vyaw, ax, ay, az.
// In a scenario file a mask is a JSON array of 15 booleans, e.g. "imu0_config": [false,
// false, false, false, false, false, false, false, false, false, false, true, false, false,
// false]. The parameter visitors have no array field, so a Params struct lists a mask with
// visitSensorConfig(): JsonReader only marks the key as read (readSensorConfig() parses it
// from the raw JSON), the other visitors see it as its JSON text.
#pragma once

#include <array>
#include <initializer_list>
#include <optional>
#include <string>
#include <type_traits>

#include "core/params.h"

namespace carbench::estimation {

enum class RlField : int { kX, kY, kZ, kRoll, kPitch, kYaw, kVx, kVy, kVz, kVroll, kVpitch, kVyaw, kAx, kAy, kAz };

inline constexpr int kSensorConfigSize = 15;

struct SensorConfig {
  std::array<bool, kSensorConfigSize> fuse{};

  bool operator[](RlField f) const { return fuse[static_cast<std::size_t>(f)]; }
  bool& operator[](RlField f) { return fuse[static_cast<std::size_t>(f)]; }
  bool operator==(const SensorConfig&) const = default;
  bool any() const;
};

// The mask that fuses exactly `fields`.
SensorConfig makeSensorConfig(std::initializer_list<RlField> fields);
// robot_localization's name of field `i` ("x" ... "az").
const char* sensorConfigFieldName(int i);
// The mask as a JSON array text: "[false, false, ..., true, false, false, false]".
std::string formatSensorConfig(const SensorConfig& config);

// Reads `object[key]` when present: a JSON array of 15 booleans (or a string holding one, as
// the effective configuration writes it). Errors are ConfigError naming `source` and
// `prefix + key`. Nothing when the key is absent.
std::optional<SensorConfig> readSensorConfig(const core::Json* object, const std::string& source,
                                             const std::string& prefix, const std::string& key);

// Checks that `config` asks only for fields in `supported` or in `ignored` (the fields
// robot_localization's two_d_mode drops: z, roll, pitch, vz, vroll, vpitch, az); any other
// true field is a ConfigError naming the key, the field and `why_not`.
void checkSensorConfig(const SensorConfig& config, std::initializer_list<RlField> supported, const std::string& source,
                       const std::string& key_path, const std::string& why_not);

// Lists a mask in a Params struct's visit().
template <class V>
void visitSensorConfig(V& v, const char* key, SensorConfig& config, const char* doc) {
  if constexpr (std::is_same_v<V, core::JsonReader>) {
    v.ignore(key);  // parsed from the raw JSON by readSensorConfig()
  } else {
    std::string text = formatSensorConfig(config);
    v.text(key, text, doc);
  }
}

}  // namespace carbench::estimation
