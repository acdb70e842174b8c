#include "scenario/scenario.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include <fmt/format.h>

#include "control/controller.h"
#include "core/error.h"
#include "core/files.h"
#include "estimation/estimator.h"
#include "scenario/run_tasks.h"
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

// "goal" and "criteria", read with the other top-level keys but kept out of TopLevel: the
// effective configuration records them as written.
struct Targets {
  GoalValue goal;
  std::map<std::string, CriterionBounds> criteria;

  template <class V>
  void visit(V& v) {
    v.oneOf("goal", goal, "goal mode instead of path: \"world\" for the goal the world defines (its \"goal\" site), or a pose; planner.type navigation drives");
    v.map("criteria", criteria, {.item = "metric", .doc = "pass/fail bounds on the result's metrics; a path-following run also fails on a collision unless they bound collisions"});
  }

  void validate(const core::ParamCheck& check) const {
    if (const auto* name = std::get_if<std::string>(&goal); name != nullptr && *name != "world") {
      check.fail(fmt::format("goal = \"{}\" is not one of: world (or write a pose {{\"x\": m, \"y\": m, \"yaw\": rad}})", *name));
    }
    const std::vector<std::string> names = criterionMetrics();
    for (const auto& [metric, bounds] : criteria) {
      if (std::find(names.begin(), names.end(), metric) == names.end()) {
        check.fail(fmt::format("criteria.{} is not a metric; metrics: {}", metric, fmt::join(names, ", ")));
      }
    }
  }
};

// The criteria as written; a path-following run (no goal) also fails on any collision unless
// the scenario bounds "collisions" itself. Goal mode has its own outcome (nav_collision).
std::vector<Criterion> criteriaOf(const Targets& t, bool path_following) {
  std::vector<Criterion> out;
  for (const auto& [metric, bounds] : t.criteria) {
    if (bounds.max) out.push_back({metric, "max", *bounds.max});
    if (bounds.min) out.push_back({metric, "min", *bounds.min});
  }
  if (path_following && !t.criteria.contains("collisions")) out.push_back({"collisions", "max", 0.0, true});
  return out;
}

std::optional<GoalSpec> goalOf(const Targets& t) {
  if (std::holds_alternative<std::string>(t.goal)) return GoalSpec{true, {}};
  if (const auto* pose = std::get_if<GoalPose>(&t.goal)) return GoalSpec{false, {*pose->x, *pose->y, pose->yaw}};
  return std::nullopt;
}

const Json* member(const Json& j, const char* key) {
  auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

// A suite's "scenarios" entry as a resolved file and its overrides.
SuiteEntry resolveEntry(const std::string& suite_file, std::size_t index, const std::variant<std::string, SuiteEntryFile>& written) {
  SuiteEntry entry;
  if (const auto* name = std::get_if<std::string>(&written)) {
    entry.file = *name;
  } else {
    const auto& object = std::get<SuiteEntryFile>(written);
    entry.file = object.file;
    for (const auto& [k, v] : object.set) entry.overrides.push_back(k + "=" + v.dump());
  }
  entry.file = (fs::path(suite_file).parent_path() / entry.file).lexically_normal().string();
  if (!core::isFile(entry.file)) {
    throw core::ConfigError(fmt::format("{}: scenarios[{}].file: {} does not exist", suite_file, index, entry.file));
  }
  return entry;
}

}  // namespace

std::vector<std::string> criterionMetrics() {
  std::vector<std::string> names = metricNames();
  for (const auto& n : slam::localizationMetricNames()) names.push_back(n);  // SLAM / AMCL runs
  names.insert(names.end(), navMetricNames().begin(), navMetricNames().end());
  return names;
}

Scenario parseScenario(const Json& j_in, const std::string& source) {
  if (!j_in.is_object()) throw core::ConfigError(fmt::format("{}: a scenario must be a JSON object", source));
  const Json j = sim::applyCarPreset(j_in, source);
  Scenario s;
  s.source = source;
  s.name = fs::path(source).stem().string();
  Targets targets;
  {
    TopLevel top{&s};
    core::JsonReader reader(&j, source, "");
    for (const char* k : {"estimator", "controller", "planner", "path", "localization"}) reader.ignore(k);
    top.visit(reader);
    targets.visit(reader);
    reader.finish();
    reader.validate(targets);
  }
  if (j.contains("name")) {
    if (const std::string why = core::folderNameProblem(s.name); !why.empty()) {
      throw core::ConfigError(fmt::format("{}: name = \"{}\" {}", source, s.name.size() > 60 ? s.name.substr(0, 60) + "..." : s.name, why));
    }
  }
  sim::validateSimParams(s.sim, source);

  s.estimator = splitComponent(member(j, "estimator"), source, "estimator.", &s.estimator_timing);
  s.controller = splitComponent(member(j, "controller"), source, "controller.", &s.controller_timing);
  const estimation::CarNominal nominal{s.sim.car.geometry.wheel_radius_m, s.sim.car.nominalTrack(),
                                       s.sim.encoders.ticks_per_rev};
  estimation::makeEstimator(&s.estimator, source, nominal);  // validates
  control::makeController(&s.controller, source);            // validates

  const Json* goal = member(j, "goal");
  // The planner's type defaults to navigation with a goal, else path_follow.
  Json planner = member(j, "planner") != nullptr ? *member(j, "planner") : Json::object();
  if (planner.is_object() && !planner.contains("type")) planner["type"] = goal != nullptr ? "navigation" : "path_follow";
  s.planner = plannerTable().effective(&planner, source, "planner.");
  const std::string planner_type = s.planner["type"];
  const Json* path = member(j, "path");
  Json path_json;
  if (goal != nullptr) {
    if (path != nullptr) throw core::ConfigError(fmt::format("{}: give either path or goal, not both", source));
    if (planner_type != "navigation") throw core::ConfigError(fmt::format("{}: a goal needs planner.type \"navigation\"", source));
    s.goal = goalOf(targets);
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
  s.criteria = criteriaOf(targets, !s.goal.has_value());
  s.localization = splitComponent(member(j, "localization"), source, "localization.", &s.localization_use);
  s.localization = slam::localizationTable().effective(&s.localization, source, "localization.");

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
  if (s.localizes()) {
    resolved["localization"] = s.localization;
    const Json use = core::toJson(s.localization_use);
    for (const auto& [k, v] : use.items()) resolved["localization"][k] = v;
  }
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
  append(core::describeParams<Targets>());
  append(plannerTable().describe("planner."));
  append(core::describeParams<EstimatorTiming>("estimator."));
  append(estimation::describeEstimators());
  append(core::describeParams<LocalizationUse>("localization."));
  append(slam::localizationTable().describe("localization."));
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

std::vector<Scenario> loadSuiteScenarios(const Suite& suite, const std::string& file, const std::vector<std::string>& sets) {
  std::vector<Scenario> out;
  std::map<std::string, std::size_t> entry_of;  // name -> first entry (1-based)
  for (std::size_t i = 0; i < suite.entries.size(); ++i) {
    std::vector<std::string> all = sets;
    all.insert(all.end(), suite.entries[i].overrides.begin(), suite.entries[i].overrides.end());
    out.push_back(loadScenario(suite.entries[i].file, all));
    const auto [it, fresh] = entry_of.emplace(out.back().name, i + 1);
    if (!fresh) {
      throw core::ConfigError(fmt::format(
          "{}: scenarios entries {} and {} are both named \"{}\" (their results would share a folder); give one its own "
          "name, e.g. {{\"file\": \"{}\", \"set\": {{\"name\": \"{}_2\"}}}}",
          file, it->second, i + 1, it->first, suite.entries[i].file, it->first));
    }
  }
  return out;
}

Suite loadSuite(const std::string& file) {
  const Json j = core::loadJsonFile(file);
  SuiteFile written;
  written.name = fs::path(file).stem().string();
  core::readParamsInto(written, &j, file);
  if (const std::string why = core::folderNameProblem(written.name); j.contains("name") && !why.empty()) {
    throw core::ConfigError(fmt::format("{}: name = \"{}\" {}", file, written.name, why));
  }
  Suite suite{written.name, written.description, {}, written.grid, written.seeds};
  for (std::size_t i = 0; i < written.scenarios.size(); ++i) suite.entries.push_back(resolveEntry(file, i, written.scenarios[i]));
  return suite;
}

std::vector<core::ParamDoc> describeSuiteKeys() { return core::describeParams<SuiteFile>(); }

void CriterionBounds::validate(const core::ParamCheck& check) const {
  if (!max && !min) check.fail("max or min is required (a criterion bounds its metric from above, below or both)");
}

void GoalPose::validate(const core::ParamCheck& check) const {
  if (!x || !y) check.fail(fmt::format("{} is required (a goal needs x and y)", x ? "y" : "x"));
}

void SuiteEntryFile::validate(const core::ParamCheck& check) const {
  if (file.empty()) check.fail("file is required (the scenario file of this entry)");
}

void SuiteFile::validate(const core::ParamCheck& check) const {
  if (scenarios.empty()) check.fail("scenarios is required: a non-empty list of scenario files");
}

}  // namespace carbench::scenario
