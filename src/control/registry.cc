// The controller table: one row per path tracker. Adding a tracker is its own file plus a row.
#include "control/controller.h"
#include "control/mpc.h"
#include "control/pid.h"
#include "control/pure_pursuit.h"
#include "control/regulated_pure_pursuit.h"
#include "control/sliding_mode.h"
#include "control/stanley.h"

namespace carbench::control {
namespace {

// Pure pursuit's lookahead arrays are parsed by hand (the visitor has no arrays): its own codec.
std::vector<core::ParamDoc> describePurePursuit(const std::string& prefix) {
  auto rows = core::describeParams<PurePursuitParams>(prefix);
  auto after_mode = rows.begin();
  while (after_mode != rows.end() && after_mode->key != prefix + "lookahead.mode") ++after_mode;
  if (after_mode != rows.end()) ++after_mode;
  after_mode = rows.insert(after_mode, {prefix + "lookahead.table", "array", "m/s, m", "[]", "[[v >= 0, 0 < L <= 10], ...], v increasing",
                                        "breakpoints [[v, L], ...] for mode \"table\": linear interpolation, constant beyond the ends"});
  rows.insert(after_mode + 1, {prefix + "lookahead.polynomial", "array", "m", "[]", "finite numbers",
                               "coefficients [c0, c1, ...] for mode \"polynomial\": L = c0 + c1 v + c2 v^2 + ..."});
  return rows;
}

const core::ParamsCodec<PurePursuitParams> kPurePursuitCodec{&readPurePursuitParams, &toJson, &describePurePursuit};

}  // namespace

const ControllerTable& controllerTable() {
  static const ControllerTable table(
      "path-tracking controller", "pure_pursuit",
      {
          ControllerTable::row<PurePursuit, PurePursuitParams>(
              "pure_pursuit", "pure pursuit with a speed-scaled lookahead and delay compensation", kPurePursuitCodec),
          ControllerTable::row<Stanley, StanleyParams>("stanley", "Stanley: heading error plus atan of the cross-track error"),
          ControllerTable::row<Pid, PidParams>("pid", "PID on the cross-track error with curvature feed-forward"),
          ControllerTable::row<SlidingMode, SlidingModeParams>("sliding_mode", "kinematic sliding-mode tracking"),
          ControllerTable::row<RegulatedPurePursuit, RegulatedPurePursuitParams>(
              "regulated_pure_pursuit", "Nav2's regulated pure pursuit: curvature- and approach-regulated speed"),
          ControllerTable::row<Mpc, MpcParams>("mpc", "linear time-varying MPC on the path-frame error dynamics"),
      });
  return table;
}

const std::vector<std::string>& controllerTypes() { return controllerTable().names(); }

std::unique_ptr<Controller> makeController(const core::Json* object, const std::string& source, const std::string& prefix) {
  return controllerTable().make(object, source, prefix);
}

core::Json effectiveControllerConfig(const core::Json* object, const std::string& source, const std::string& prefix) {
  return controllerTable().effective(object, source, prefix);
}

std::vector<core::ParamDoc> describeControllers(const std::string& prefix) { return controllerTable().describe(prefix); }

}  // namespace carbench::control
