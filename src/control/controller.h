// Path-tracking controllers: one interface, chosen by name from the scenario's "controller"
// object ({"type": "pure_pursuit", ...params}). MuJoCo-free: they see messages only.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/messages.h"
#include "core/params.h"
#include "core/registry.h"
#include "core/path.h"
#include "core/se2.h"

namespace carbench::control {

// What a controller knows when it computes a command.
struct ControllerInput {
  double stamp = 0.0;       // s, when the command is computed
  core::Pose2 pose;         // estimated pose in the path's frame
  double v = 0.0;           // m/s, estimated forward speed
  double omega = 0.0;       // rad/s, estimated yaw rate
  double last_cmd_v = 0.0;  // the previous command the controller published
  double last_cmd_omega = 0.0;
};

// Debug output for trajectory files and overlays.
struct ControllerDebug {
  std::optional<core::Pose2> lookahead;  // the point the controller steers to, if it has one
  std::optional<core::Pose2> predicted;  // the delay-compensated pose, if it predicts
  double lateral_error = 0.0;            // m, its own view of the lateral error
};

class Controller {
 public:
  virtual ~Controller() = default;
  // Forgets all state (filters, integrators, progress along the path).
  virtual void reset() = 0;
  virtual void setPath(const core::Path& path) = 0;
  // The command for this control tick, already through the velocity limiter. `dt` is the
  // control period.
  virtual core::Twist compute(const ControllerInput& in, double dt) = 0;
  // True once the end of the path has been reached (the controller then commands zero).
  virtual bool finished() const = 0;
  virtual ControllerDebug debug() const { return {}; }
};

// The controller kind: one row per path tracker (src/control/registry.cc), "pure_pursuit" by default.
using ControllerTable = core::ComponentTable<Controller>;
const ControllerTable& controllerTable();

// The table's names: "pure_pursuit", "stanley", "pid", "sliding_mode", "regulated_pure_pursuit", "mpc".
const std::vector<std::string>& controllerTypes();

// Builds the controller that `object` names (null: the default, pure_pursuit). Errors name
// `source` and the keys under `prefix` (e.g. "controller.").
std::unique_ptr<Controller> makeController(const core::Json* object, const std::string& source,
                                           const std::string& prefix = "controller.");

// The parameter table of every controller type, for `carbench params` and docs. The first row
// is prefix + "type"; then each type's rows are named prefix + type + "." + key (e.g.
// "controller.pure_pursuit.lookahead_gain"), while in a scenario that key is written
// prefix + key next to "type": type (e.g. {"controller": {"type": "pure_pursuit",
// "lookahead_gain": 0.6}}).
std::vector<core::ParamDoc> describeControllers(const std::string& prefix = "controller.");

// The effective configuration of the controller that `object` names: {"type": ..., every
// parameter with its value}, for writing next to a run's results. Same errors as makeController.
core::Json effectiveControllerConfig(const core::Json* object, const std::string& source,
                                     const std::string& prefix = "controller.");

}  // namespace carbench::control
