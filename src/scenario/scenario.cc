#include "scenario/scenario.h"

#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "control/controller.h"
#include "core/error.h"
#include "estimation/estimator.h"
#include "sim/car_presets.h"

namespace carbench::scenario {
namespace {

namespace fs = std::filesystem;
using core::Json;

// Everything the generic reader handles; the rest is parsed by hand below.
struct TopLevel {
  Scenario* s;
  template <class V>
  void visit(V& v) {
    v.text("name", s->name, "scenario name (results go to results/<name>/)");
    v.text("description", s->description, "what the scenario shows");
    s->sim.visit(v);  // world, car, driver, sensors
    v.num("duration_s", s->duration_s, {.unit = "s", .min = 0.1, .max = 36000, .doc = "longest simulated time; a run ends earlier once the path is completed"});
    v.integer("seed", s->seed, {.unit = "", .min = 0, .max = INT64_MAX, .doc = "seed of every noise stream (--seed overrides)"});
    v.section("scoring", s->scoring);
  }
};

// Splits runner keys (Timing) off a component object and returns the rest.
template <class Timing>
Json splitComponent(const Json* object, const std::string& source, const std::string& prefix, Timing* timing) {
  Json rest = Json::object();
  Json runner = Json::object();
  if (object != nullptr) {
    if (!object->is_object()) throw core::ConfigError(fmt::format("{}: {} must be an object", source, prefix.substr(0, prefix.size() - 1)));
    const auto runner_keys = core::describeParams<Timing>();
    for (const auto& [k, val] : object->items()) {
      const bool is_runner = std::any_of(runner_keys.begin(), runner_keys.end(), [&](const auto& r) { return r.key == k; });
      (is_runner ? runner : rest)[k] = val;
    }
  }
  *timing = core::readParams<Timing>(&runner, source, prefix);
  return rest;
}

std::vector<Criterion> readCriteria(const Json* object, const std::string& source) {
  std::vector<Criterion> out;
  if (object == nullptr) return out;
  if (!object->is_object()) throw core::ConfigError(fmt::format("{}: criteria must be an object like {{\"lateral_rms_m\": {{\"max\": 0.03}}}}", source));
  std::vector<std::string> names = metricNames();
  for (const auto& n : slam::localizationMetricNames()) names.push_back(n);  // SLAM / AMCL runs
  names.insert(names.end(), navMetricNames().begin(), navMetricNames().end());
  for (const auto& [metric, bounds] : object->items()) {
    if (std::find(names.begin(), names.end(), metric) == names.end()) {
      throw core::ConfigError(fmt::format("{}: criteria.{} is not a metric; metrics: {}", source, metric, fmt::join(names, ", ")));
    }
    if (!bounds.is_object() || bounds.empty()) {
      throw core::ConfigError(fmt::format("{}: criteria.{} must be an object with \"max\" and/or \"min\"", source, metric));
    }
    for (const auto& [op, value] : bounds.items()) {
      if (op != "max" && op != "min") {
        throw core::ConfigError(fmt::format("{}: criteria.{}.{}: expected \"max\" or \"min\"", source, metric, op));
      }
      if (!value.is_number()) throw core::ConfigError(fmt::format("{}: criteria.{}.{} must be a number", source, metric, op));
      out.push_back({metric, op, value.get<double>()});
    }
  }
  return out;
}

const Json* member(const Json& j, const char* key) {
  auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

// "goal": {"x", "y", "yaw"} or "world".
GoalSpec readGoal(const Json& g, const std::string& source) {
  GoalSpec spec;
  if (g.is_string() && g.get<std::string>() == "world") {
    spec.from_world = true;
    return spec;
  }
  if (!g.is_object()) throw core::ConfigError(fmt::format("{}: goal must be {{\"x\": m, \"y\": m, \"yaw\": rad}} or \"world\"", source));
  for (const auto& [k, v] : g.items()) {
    if (k != "x" && k != "y" && k != "yaw") throw core::ConfigError(fmt::format("{}: unknown key goal.{} (a goal has x, y, yaw)", source, k));
    if (!v.is_number() || !std::isfinite(v.get<double>()) || std::abs(v.get<double>()) > 1e4) {
      throw core::ConfigError(fmt::format("{}: goal.{} must be a finite number (|value| <= 1e4)", source, k));
    }
  }
  if (!g.contains("x") || !g.contains("y")) throw core::ConfigError(fmt::format("{}: goal needs x and y", source));
  spec.pose = {g["x"].get<double>(), g["y"].get<double>(), g.value("yaw", 0.0)};
  return spec;
}

}  // namespace

Scenario parseScenario(const Json& j_in, const std::string& source) {
  if (!j_in.is_object()) throw core::ConfigError(fmt::format("{}: a scenario must be a JSON object", source));
  const Json j = sim::applyCarPreset(j_in, source);
  Scenario s;
  s.source = source;
  s.name = fs::path(source).stem().string();
  {
    TopLevel top{&s};
    core::JsonReader reader(&j, source, "");
    for (const char* k : {"estimator", "controller", "planner", "path", "goal", "criteria", "localization"}) reader.ignore(k);
    top.visit(reader);
    reader.finish();
  }
  sim::validateSimParams(s.sim, source);

  s.estimator = splitComponent(member(j, "estimator"), source, "estimator.", &s.estimator_timing);
  s.controller = splitComponent(member(j, "controller"), source, "controller.", &s.controller_timing);
  const estimation::CarNominal nominal{s.sim.car.geometry.wheel_radius_m, s.sim.car.geometry.track_m,
                                       s.sim.encoders.ticks_per_rev};
  estimation::makeEstimator(&s.estimator, source, nominal);  // validates
  control::makeController(&s.controller, source);            // validates

  const Json* goal = member(j, "goal");
  const Json* planner = member(j, "planner");
  const std::string planner_type =
      core::componentType(planner, source, "planner.", goal != nullptr ? "navigation" : "path_follow", {"path_follow", "navigation"});
  if (planner_type == "path_follow") {
    if (planner != nullptr && planner->size() > 1) throw core::ConfigError(fmt::format("{}: planner \"path_follow\" takes no parameters", source));
    s.planner = Json{{"type", "path_follow"}};
  } else {
    s.navigation = core::readComponentParams<planning::NavigatorParams>(planner, source, "planner.");
    s.planner = core::toJson(s.navigation);
    s.planner["type"] = "navigation";
  }
  const Json* path = member(j, "path");
  Json path_json;
  if (goal != nullptr) {
    if (path != nullptr) throw core::ConfigError(fmt::format("{}: give either path or goal, not both", source));
    if (planner_type != "navigation") throw core::ConfigError(fmt::format("{}: a goal needs planner.type \"navigation\"", source));
    s.goal = readGoal(*goal, source);
  } else {
    if (planner_type == "navigation") throw core::ConfigError(fmt::format("{}: planner \"navigation\" needs a goal", source));
    if (path == nullptr) throw core::ConfigError(fmt::format("{}: path is required", source));
    path_json = *path;
    if (path_json.is_object() && !path_json.contains("start") && !path_json.contains("waypoints")) {
      // A segment path starts where the car starts.
      path_json["start"] = {{"x", s.sim.world.start_x_m}, {"y", s.sim.world.start_y_m}, {"yaw", s.sim.world.start_yaw_rad}};
    }
    s.path = planning::readPathSpec(path_json, source, "path.");
  }
  s.criteria = readCriteria(member(j, "criteria"), source);
  s.localization = slam::readLocalizationSpec(member(j, "localization"), source);

  // The effective configuration: defaults filled in for everything carbench owns.
  Json resolved = Json::object();
  TopLevel top{&s};
  core::JsonWriter writer(resolved);
  top.visit(writer);
  resolved["estimator"] = estimation::effectiveEstimatorConfig(&s.estimator, source);
  resolved["controller"] = control::effectiveControllerConfig(&s.controller, source);
  const Json estimator_timing = core::toJson(s.estimator_timing);
  const Json controller_timing = core::toJson(s.controller_timing);
  for (const auto& [k, v] : estimator_timing.items()) resolved["estimator"][k] = v;
  for (const auto& [k, v] : controller_timing.items()) resolved["controller"][k] = v;
  resolved["planner"] = s.planner;
  if (s.goal) resolved["goal"] = *goal;
  else resolved["path"] = path_json;
  // Only when used: scenarios without localization keep their configuration (and its hash).
  if (s.localization.type != "none") resolved["localization"] = core::toJson(s.localization);
  resolved["criteria"] = member(j, "criteria") != nullptr ? *member(j, "criteria") : Json::object();
  s.resolved = resolved;
  return s;
}

std::vector<core::ParamDoc> describeScenarioKeys() {
  Scenario s;
  TopLevel top{&s};
  core::DocCollector docs;
  top.visit(docs);
  std::vector<core::ParamDoc> rows = docs.rows();
  auto append = [&rows](const std::vector<core::ParamDoc>& more) { rows.insert(rows.end(), more.begin(), more.end()); };
  append(core::describeParams<planning::TrajectoryParams>("path."));
  append(core::describeParams<ControllerTiming>("controller."));
  append(control::describeControllers());
  rows.push_back({"car.preset", "string", "", "\"smart_car\"", "smart_car, jackal", "fills car and sensors.lidar with a preset (sim/car_presets.h); keys written beside it override it"});
  rows.push_back({"goal", "object", "m, rad", "(none)", "{x, y, yaw} or \"world\"", "goal mode instead of path: drive to this pose (yaw optional) or to the goal the world defines"});
  rows.push_back({"planner.type", "string", "", "\"path_follow\"", "path_follow, navigation", "path_follow tracks path; navigation (the default with a goal) plans to the goal with the keys planner.* below"});
  append(core::describeParams<planning::NavigatorParams>("planner."));
  append(core::describeParams<EstimatorTiming>("estimator."));
  append(estimation::describeEstimators());
  append(core::describeParams<slam::LocalizationSpec>("localization."));
  return rows;
}

Scenario loadScenario(const std::string& file, const std::vector<std::string>& overrides) {
  Json j = core::loadJsonFile(file);
  if (!j.is_object()) throw core::ConfigError(fmt::format("{}: a scenario must be a JSON object", file));
  for (const auto& o : overrides) core::applyOverride(j, o);
  return parseScenario(j, overrides.empty() ? file : file + " (with --set)");
}

bool isSuiteFile(const std::string& file) {
  const Json j = core::loadJsonFile(file);
  return j.is_object() && j.contains("scenarios");
}

Suite loadSuite(const std::string& file) {
  const Json j = core::loadJsonFile(file);
  Suite suite;
  suite.name = fs::path(file).stem().string();
  for (const auto& [k, v] : j.items()) {
    if (k == "name") suite.name = v.get<std::string>();
    else if (k == "description") suite.description = v.get<std::string>();
    else if (k == "grid") suite.grid = v;
    else if (k == "seeds") suite.seeds = v;
    else if (k != "scenarios") throw core::ConfigError(fmt::format("{}: unknown key {} (a suite has name, description, scenarios, and for a league grid, seeds)", file, k));
  }
  const Json& list = j.at("scenarios");
  if (!list.is_array() || list.empty()) throw core::ConfigError(fmt::format("{}: scenarios must be a non-empty array", file));
  for (std::size_t i = 0; i < list.size(); ++i) {
    const Json& e = list[i];
    const std::string key = fmt::format("scenarios[{}]", i);
    SuiteEntry entry;
    if (e.is_string()) {
      entry.file = e.get<std::string>();
    } else if (e.is_object() && e.contains("file") && e["file"].is_string()) {
      entry.file = e["file"].get<std::string>();
      for (const auto& [k, v] : e.items()) {
        if (k == "file") continue;
        if (k != "set" || !v.is_object()) throw core::ConfigError(fmt::format("{}: {}.{}: expected \"file\" and an optional \"set\" object", file, key, k));
        for (const auto& [sk, sv] : v.items()) entry.overrides.push_back(sk + "=" + sv.dump());
      }
    } else {
      throw core::ConfigError(fmt::format("{}: {} must be a file name or {{\"file\": ..., \"set\": {{...}}}}", file, key));
    }
    entry.file = (fs::path(file).parent_path() / entry.file).lexically_normal().string();
    if (!fs::is_regular_file(entry.file)) throw core::ConfigError(fmt::format("{}: {}.file: {} does not exist", file, key, entry.file));
    suite.entries.push_back(entry);
  }
  return suite;
}

}  // namespace carbench::scenario
