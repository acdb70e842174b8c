#include "estimation/sensor_config.h"

#include <fmt/format.h>

#include "core/error.h"

namespace carbench::estimation {
namespace {

constexpr const char* kFieldNames[kSensorConfigSize] = {"x",  "y",  "z",    "roll",  "pitch",  "yaw", "vx", "vy",
                                                        "vz", "vroll", "vpitch", "vyaw", "ax", "ay", "az"};

constexpr RlField kTwoDIgnored[] = {RlField::kZ,     RlField::kRoll,   RlField::kPitch, RlField::kVz,
                                    RlField::kVroll, RlField::kVpitch, RlField::kAz};

std::string shortDump(const core::Json& j) {
  std::string s = j.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

}  // namespace

bool SensorConfig::any() const {
  for (bool b : fuse) {
    if (b) return true;
  }
  return false;
}

SensorConfig makeSensorConfig(std::initializer_list<RlField> fields) {
  SensorConfig c;
  for (RlField f : fields) c[f] = true;
  return c;
}

const char* sensorConfigFieldName(int i) { return i >= 0 && i < kSensorConfigSize ? kFieldNames[i] : "?"; }

std::string formatSensorConfig(const SensorConfig& config) {
  std::string s = "[";
  for (int i = 0; i < kSensorConfigSize; ++i) s += fmt::format("{}{}", i ? ", " : "", config.fuse[i] ? "true" : "false");
  return s + "]";
}

std::optional<SensorConfig> readSensorConfig(const core::Json* object, const std::string& source,
                                             const std::string& prefix, const std::string& key) {
  if (object == nullptr || !object->is_object()) return std::nullopt;
  const auto it = object->find(key);
  if (it == object->end()) return std::nullopt;
  const std::string where = prefix + key;
  const std::string expected = fmt::format(
      "must be an array of {} booleans (x, y, z, roll, pitch, yaw, vx, vy, vz, vroll, vpitch, vyaw, ax, ay, az)",
      kSensorConfigSize);
  core::Json value = *it;
  if (value.is_string()) {
    // The effective configuration writes a mask as its JSON text.
    try {
      value = core::Json::parse(value.get<std::string>());
    } catch (const core::Json::parse_error&) {
      throw core::ConfigError(fmt::format("{}: {} {}, got {}", source, where, expected, shortDump(*it)));
    }
  }
  if (!value.is_array()) throw core::ConfigError(fmt::format("{}: {} {}, got {}", source, where, expected, shortDump(*it)));
  if (value.size() != static_cast<std::size_t>(kSensorConfigSize)) {
    throw core::ConfigError(fmt::format("{}: {} {}, got {} elements", source, where, expected, value.size()));
  }
  SensorConfig c;
  for (int i = 0; i < kSensorConfigSize; ++i) {
    const core::Json& e = value[static_cast<std::size_t>(i)];
    if (!e.is_boolean()) {
      throw core::ConfigError(fmt::format("{}: {} {}, element {} ({}) is {}", source, where, expected, i, kFieldNames[i],
                                          shortDump(e)));
    }
    c.fuse[static_cast<std::size_t>(i)] = e.get<bool>();
  }
  return c;
}

void checkSensorConfig(const SensorConfig& config, std::initializer_list<RlField> supported, const std::string& source,
                       const std::string& key_path, const std::string& why_not) {
  for (int i = 0; i < kSensorConfigSize; ++i) {
    if (!config.fuse[static_cast<std::size_t>(i)]) continue;
    const auto f = static_cast<RlField>(i);
    bool ok = false;
    for (RlField s : supported) ok = ok || s == f;
    for (RlField s : kTwoDIgnored) ok = ok || s == f;
    if (!ok) {
      throw core::ConfigError(fmt::format("{}: {}: {} (element {}) cannot be fused: {}", source, key_path, kFieldNames[i], i,
                                          why_not));
    }
  }
}

}  // namespace carbench::estimation
