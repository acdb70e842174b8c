// State estimators: one interface, chosen by name from the scenario's "estimator" object
// ({"type": "ekf", ...params}). MuJoCo-free: they see messages only, in the order the runner
// delivers them (delivery time), each carrying its measurement stamp.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/messages.h"
#include "core/params.h"
#include "core/registry.h"
#include "core/se2.h"

namespace carbench::estimation {

// What the stack is told about the car: the nominal (possibly wrong) geometry.
struct CarNominal {
  double wheel_radius_m = 0.0325;
  double track_m = 0.165;
  int ticks_per_rev = 1320;
};

class Estimator {
 public:
  virtual ~Estimator() = default;
  // Starts over at a known pose (the scenario's start pose) at time `stamp`.
  virtual void reset(const core::Pose2& initial_pose, double stamp) = 0;
  virtual void onEncoders(const core::WheelEncoders&) {}
  virtual void onImu(const core::Imu&) {}
  virtual void onYaw(const core::YawAngle&) {}
  // Only for an estimator that wantsScans() (none of the shipped ones does).
  virtual void onScan(const core::LaserScan&) {}
  // Only the "truth" estimator uses it; it is delivered to no other.
  virtual void onGroundTruth(const core::GroundTruth&) {}
  // The command the controller published (an input to the prediction model).
  virtual void onCommand(const core::Twist&) {}
  // The estimate at `now` (pose in the path/world frame, twist in base_link), predicted
  // forward from the last update where the estimator does that.
  virtual core::Odometry estimate(double now) const = 0;
  // True when the estimator needs ground truth messages (only "truth").
  virtual bool wantsGroundTruth() const { return false; }
  // True when the estimator uses laser scans.
  virtual bool wantsScans() const { return false; }
};

// True when deliver() hands `msg` to the estimator: a scan only when it wantsScans(), ground
// truth only when it wantsGroundTruth(), every other message always. The runner queues only
// these for the estimator's next tick (a scan is the one message whose copy allocates).
bool accepts(const Estimator& estimator, const core::SensorMessage& msg);

// Hands one delivered message to the matching on*() method, if the estimator accepts() it.
void deliver(Estimator& estimator, const core::SensorMessage& msg);

// The estimator kind: one row per estimator (src/estimation/registry.cc), "ekf" by default; each
// is built with the car's nominal geometry.
using EstimatorTable = core::ComponentTable<Estimator, const CarNominal&>;
const EstimatorTable& estimatorTable();

// The table's names: "ekf", "ekf_jp61", "wheel_odometry", "truth".
const std::vector<std::string>& estimatorTypes();

std::unique_ptr<Estimator> makeEstimator(const core::Json* object, const std::string& source, const CarNominal& car,
                                         const std::string& prefix = "estimator.");

std::vector<core::ParamDoc> describeEstimators(const std::string& prefix = "estimator.");

// The type plus every parameter with its effective value (for config.json).
core::Json effectiveEstimatorConfig(const core::Json* object, const std::string& source,
                                    const std::string& prefix = "estimator.");

}  // namespace carbench::estimation
