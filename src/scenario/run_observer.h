// Observers of a closed-loop run: video rendering, bag recording and other artefacts hook into
// the runner here without changing it. An observer only watches: it must not change the
// simulation, the stack or the random streams, so a run with observers gives the same metrics
// as one without (tests check this for every observer that ships).
#pragma once

#include <optional>
#include <string>

#include "core/messages.h"
#include "core/path.h"

namespace carbench::sim {
class Simulator;
}
namespace carbench::estimation {
class Estimator;
}
namespace carbench::slam {
class LocalizationStage;
}

namespace carbench::scenario {

struct Scenario;
struct RunResult;

// What the stack is doing at this instant, for overlays and recordings.
struct StackView {
  const core::Odometry* estimate = nullptr;  // latest estimate the controller sees (odom frame)
  const core::Twist* command = nullptr;      // last command published
  const core::LaserScan* last_scan = nullptr;  // last scan delivered to the stack (nullptr before the first)
  // map -> odom as the localization publishes it (identity without SLAM/AMCL).
  core::Pose2 map_to_odom;
  // The estimator: estimate(now) is the odom -> base_link pose the scorer samples at this instant.
  const estimation::Estimator* estimator = nullptr;
  // The localization stage (SLAM / AMCL; nullptr without one): its map-frame pose, covariance and
  // map. It lives until the observers' onFinish has returned.
  const slam::LocalizationStage* localization = nullptr;
  // The controller's lookahead / target point in the odom frame, when it has one.
  std::optional<core::Pose2> lookahead;
};

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  // Once, after the simulator and the stack are built. `path` is the reference (time-shifted by
  // the start delay) in the odom/world frame.
  virtual void onStart(const Scenario& /*scenario*/, const sim::Simulator& /*sim*/, const core::Path& /*path*/) {}
  // After every physics step (the observer decides its own rate from sim.now()).
  virtual void onStep(const sim::Simulator& /*sim*/, const StackView& /*stack*/) {}
  // Every sensor message as it is delivered to the stack (stamp = measurement time).
  virtual void onMessage(double /*t_delivered*/, const core::SensorMessage& /*message*/) {}
  // Every estimate the estimator publishes, when it becomes available to the controller.
  virtual void onEstimate(double /*t*/, const core::Odometry& /*estimate*/) {}
  // Every command the controller publishes.
  virtual void onCommand(const core::Twist& /*command*/) {}
  // At the end, with the scored result (an observer may add artefact metrics, never change
  // existing ones). Exceptions thrown here are errors of the artefact, reported by the caller.
  virtual void onFinish(const RunResult& /*result*/) {}
};

}  // namespace carbench::scenario
