// The controller registry: names, construction from a scenario's "controller" object, docs.
#include <memory>

#include "control/controller.h"
#include "control/mpc.h"
#include "control/pid.h"
#include "control/pure_pursuit.h"
#include "control/regulated_pure_pursuit.h"
#include "control/sliding_mode.h"
#include "control/stanley.h"

namespace carbench::control {

const std::vector<std::string>& controllerTypes() {
  static const std::vector<std::string> types = {"pure_pursuit", "stanley", "pid", "sliding_mode", "regulated_pure_pursuit", "mpc"};
  return types;
}

namespace {

const char* const kDefaultType = "pure_pursuit";

std::string typeOf(const core::Json* object, const std::string& source, const std::string& prefix) {
  return core::componentType(object, source, prefix, kDefaultType, controllerTypes());
}

}  // namespace

std::unique_ptr<Controller> makeController(const core::Json* object, const std::string& source,
                                           const std::string& prefix) {
  const std::string type = typeOf(object, source, prefix);
  if (type == "stanley") return std::make_unique<Stanley>(core::readComponentParams<StanleyParams>(object, source, prefix));
  if (type == "pid") return std::make_unique<Pid>(core::readComponentParams<PidParams>(object, source, prefix));
  if (type == "sliding_mode") {
    return std::make_unique<SlidingMode>(core::readComponentParams<SlidingModeParams>(object, source, prefix));
  }
  if (type == "regulated_pure_pursuit") {
    return std::make_unique<RegulatedPurePursuit>(core::readComponentParams<RegulatedPurePursuitParams>(object, source, prefix));
  }
  if (type == "mpc") return std::make_unique<Mpc>(core::readComponentParams<MpcParams>(object, source, prefix));
  return std::make_unique<PurePursuit>(readPurePursuitParams(object, source, prefix));
}

core::Json effectiveControllerConfig(const core::Json* object, const std::string& source, const std::string& prefix) {
  const std::string type = typeOf(object, source, prefix);
  core::Json out;
  if (type == "stanley") out = core::toJson(core::readComponentParams<StanleyParams>(object, source, prefix));
  else if (type == "pid") out = core::toJson(core::readComponentParams<PidParams>(object, source, prefix));
  else if (type == "sliding_mode") out = core::toJson(core::readComponentParams<SlidingModeParams>(object, source, prefix));
  else if (type == "regulated_pure_pursuit") out = core::toJson(core::readComponentParams<RegulatedPurePursuitParams>(object, source, prefix));
  else if (type == "mpc") out = core::toJson(core::readComponentParams<MpcParams>(object, source, prefix));
  else out = toJson(readPurePursuitParams(object, source, prefix));
  out["type"] = type;
  return out;
}

std::vector<core::ParamDoc> describeControllers(const std::string& prefix) {
  std::string types;
  for (const auto& t : controllerTypes()) types += (types.empty() ? "" : ", ") + t;
  std::vector<core::ParamDoc> rows;
  rows.push_back({prefix + "type", "string", "", std::string("\"") + kDefaultType + "\"", types,
                  "path-tracking controller; the rows " + prefix + "<type>.<key> below are written " + prefix +
                      "<key> in a scenario"});
  auto append = [&rows](const std::vector<core::ParamDoc>& more) { rows.insert(rows.end(), more.begin(), more.end()); };

  const std::string pp = prefix + "pure_pursuit.";
  auto pp_rows = core::describeParams<PurePursuitParams>(pp);
  // The lookahead arrays are parsed by hand (the visitor has no arrays); document them next to the mode.
  auto after_mode = pp_rows.begin();
  while (after_mode != pp_rows.end() && after_mode->key != pp + "lookahead.mode") ++after_mode;
  if (after_mode != pp_rows.end()) ++after_mode;
  after_mode = pp_rows.insert(after_mode, {pp + "lookahead.table", "array", "m/s, m", "[]", "[[v >= 0, 0 < L <= 10], ...], v increasing",
                                           "breakpoints [[v, L], ...] for mode \"table\": linear interpolation, constant beyond the ends"});
  pp_rows.insert(after_mode + 1, {pp + "lookahead.polynomial", "array", "m", "[]", "finite numbers",
                                  "coefficients [c0, c1, ...] for mode \"polynomial\": L = c0 + c1 v + c2 v^2 + ..."});
  append(pp_rows);
  append(core::describeParams<StanleyParams>(prefix + "stanley."));
  append(core::describeParams<PidParams>(prefix + "pid."));
  append(core::describeParams<SlidingModeParams>(prefix + "sliding_mode."));
  append(core::describeParams<RegulatedPurePursuitParams>(prefix + "regulated_pure_pursuit."));
  append(core::describeParams<MpcParams>(prefix + "mpc."));
  return rows;
}

}  // namespace carbench::control
