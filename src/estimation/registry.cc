// The estimator table: one row per estimator. Adding an estimator is its own file plus a row.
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

// The EKF's masks travel through the visitors as JSON text: written as the arrays users type,
// documented as what they are.
template <class P>
core::Json writeEkf(const P& params) {
  core::Json out = core::toJson(params);
  for (auto& [key, value] : out.items()) {
    if (key.ends_with("_config") && value.is_string()) value = core::Json::parse(value.template get<std::string>());
  }
  return out;
}

template <class P>
std::vector<core::ParamDoc> describeEkf(const std::string& prefix) {
  auto rows = core::describeParams<P>(prefix);
  for (auto& r : rows) {
    if (!r.key.ends_with("_config")) continue;
    r.type = "bool[15]";
    if (r.default_value.size() >= 2 && r.default_value.front() == '"') r.default_value = r.default_value.substr(1, r.default_value.size() - 2);
    r.range = "15 booleans";
  }
  return rows;
}

template <class P>
core::ParamsCodec<P> ekfCodec() {
  return {&readEkfParams<P>, &writeEkf<P>, &describeEkf<P>};
}

}  // namespace

const EstimatorTable& estimatorTable() {
  static const EstimatorTable table(
      "state estimator", "ekf",
      {
          EstimatorTable::row<EkfEstimator, EkfParams>("ekf", "EKF on the wheel twist and the gyro", ekfCodec<EkfParams>()),
          EstimatorTable::row<EkfEstimator, EkfJp61Params>("ekf_jp61", "the same EKF with JP61 yaw fusion",
                                                           ekfCodec<EkfJp61Params>()),
          EstimatorTable::row<WheelOdometryEstimator, WheelOdometryParams>("wheel_odometry", "encoders only"),
          EstimatorTable::row<TruthEstimator, TruthParams>("truth", "ground truth, for comparison only"),
      });
  return table;
}

const std::vector<std::string>& estimatorTypes() { return estimatorTable().names(); }

std::unique_ptr<Estimator> makeEstimator(const core::Json* object, const std::string& source, const CarNominal& car,
                                         const std::string& prefix) {
  checkCar(car, source);
  return estimatorTable().make(object, source, prefix, car);
}

std::vector<core::ParamDoc> describeEstimators(const std::string& prefix) { return estimatorTable().describe(prefix); }

core::Json effectiveEstimatorConfig(const core::Json* object, const std::string& source, const std::string& prefix) {
  return estimatorTable().effective(object, source, prefix);
}

bool accepts(const Estimator& est, const core::SensorMessage& msg) {
  if (std::holds_alternative<core::LaserScan>(msg)) return est.wantsScans();
  if (std::holds_alternative<core::GroundTruth>(msg)) return est.wantsGroundTruth();
  return true;
}

void deliver(Estimator& est, const core::SensorMessage& msg) {
  if (!accepts(est, msg)) return;
  std::visit(
      [&](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, core::LaserScan>) est.onScan(m);
        else if constexpr (std::is_same_v<T, core::Imu>) est.onImu(m);
        else if constexpr (std::is_same_v<T, core::YawAngle>) est.onYaw(m);
        else if constexpr (std::is_same_v<T, core::WheelEncoders>) est.onEncoders(m);
        else if constexpr (std::is_same_v<T, core::GroundTruth>) est.onGroundTruth(m);
      },
      msg);
}

}  // namespace carbench::estimation
