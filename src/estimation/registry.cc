// The estimator registry: "ekf", "ekf_jp61", "wheel_odometry", "truth".
#include <variant>

#include <fmt/format.h>

#include "core/error.h"
#include "estimation/ekf.h"
#include "estimation/estimator.h"
#include "estimation/sensor_config.h"
#include "estimation/truth.h"
#include "estimation/wheel_odometry.h"

namespace carbench::estimation {
namespace {

void checkCar(const CarNominal& car, const std::string& source) {
  if (!(car.wheel_radius_m > 0.0) || !(car.track_m > 0.0)) {
    throw core::ConfigError(fmt::format("{}: the estimator needs a positive nominal wheel radius and track (got {} m, {} m)",
                                        source, car.wheel_radius_m, car.track_m));
  }
}

// Rows of a type's parameters, each doc tagged with the types it applies to.
void appendRows(std::vector<core::ParamDoc>& out, std::vector<core::ParamDoc> rows, const std::string& tag) {
  for (auto& r : rows) {
    if (r.key.ends_with("_config")) {
      // A mask is listed as text by its visitor; say what it really is.
      r.type = "bool[15]";
      if (r.default_value.size() >= 2 && r.default_value.front() == '"') {
        r.default_value = r.default_value.substr(1, r.default_value.size() - 2);
      }
      r.range = "15 booleans";
    }
    r.doc = "[" + tag + "] " + r.doc;
    out.push_back(std::move(r));
  }
}

}  // namespace

const std::vector<std::string>& estimatorTypes() {
  static const std::vector<std::string> types{"ekf", "ekf_jp61", "wheel_odometry", "truth"};
  return types;
}

std::unique_ptr<Estimator> makeEstimator(const core::Json* object, const std::string& source, const CarNominal& car,
                                         const std::string& prefix) {
  const std::string type = core::componentType(object, source, prefix, "ekf", estimatorTypes());
  if (type == "truth") return std::make_unique<TruthEstimator>(core::readComponentParams<TruthParams>(object, source, prefix));
  checkCar(car, source);
  if (type == "wheel_odometry") {
    return std::make_unique<WheelOdometryEstimator>(car, core::readComponentParams<WheelOdometryParams>(object, source, prefix));
  }
  if (type == "ekf_jp61") return std::make_unique<EkfEstimator>(car, readEkfParams<EkfJp61Params>(object, source, prefix));
  return std::make_unique<EkfEstimator>(car, readEkfParams<EkfParams>(object, source, prefix));
}

std::vector<core::ParamDoc> describeEstimators(const std::string& prefix) {
  std::vector<core::ParamDoc> out;
  std::string types;
  for (const auto& t : estimatorTypes()) types += (types.empty() ? "" : ", ") + t;
  out.push_back({prefix + "type", "string", "", "\"ekf\"", types,
                 "the estimator: ekf (EKF, wheel twist + gyro), ekf_jp61 (the same with JP61 yaw fusion), wheel_odometry "
                 "(encoders only), truth (ground truth)"});
  const auto ekf_rows = core::describeParams<EkfParams>(prefix);
  appendRows(out, ekf_rows, "ekf, ekf_jp61");
  // ekf_jp61 shares the keys; list only the defaults that differ.
  std::vector<core::ParamDoc> jp61_rows;
  for (const auto& r : core::describeParams<EkfJp61Params>(prefix)) {
    for (const auto& e : ekf_rows) {
      if (e.key == r.key && e.default_value != r.default_value) jp61_rows.push_back(r);
    }
  }
  appendRows(out, jp61_rows, "ekf_jp61");
  appendRows(out, core::describeParams<WheelOdometryParams>(prefix), "wheel_odometry");
  appendRows(out, core::describeParams<TruthParams>(prefix), "truth");
  return out;
}

core::Json effectiveEstimatorConfig(const core::Json* object, const std::string& source, const std::string& prefix) {
  const std::string type = core::componentType(object, source, prefix, "ekf", estimatorTypes());
  core::Json out;
  if (type == "truth") out = core::toJson(core::readComponentParams<TruthParams>(object, source, prefix));
  else if (type == "wheel_odometry") out = core::toJson(core::readComponentParams<WheelOdometryParams>(object, source, prefix));
  else if (type == "ekf_jp61") out = core::toJson(readEkfParams<EkfJp61Params>(object, source, prefix));
  else out = core::toJson(readEkfParams<EkfParams>(object, source, prefix));
  // Masks travel through the visitors as JSON text; write them as the arrays users type.
  for (auto& [key, value] : out.items()) {
    if (key.ends_with("_config") && value.is_string()) value = core::Json::parse(value.get<std::string>());
  }
  out["type"] = type;
  return out;
}

void deliver(Estimator& est, const core::SensorMessage& msg) {
  std::visit(
      [&](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, core::LaserScan>) est.onScan(m);
        else if constexpr (std::is_same_v<T, core::Imu>) est.onImu(m);
        else if constexpr (std::is_same_v<T, core::YawAngle>) est.onYaw(m);
        else if constexpr (std::is_same_v<T, core::WheelEncoders>) est.onEncoders(m);
        else if constexpr (std::is_same_v<T, core::GroundTruth>) {
          if (est.wantsGroundTruth()) est.onGroundTruth(m);
        }
      },
      msg);
}

}  // namespace carbench::estimation
