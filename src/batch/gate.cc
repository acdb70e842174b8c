#include "batch/gate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>

#include <fmt/format.h>

#include "core/error.h"
#include "core/files.h"
#include "scenario/metrics.h"
#include "scenario/results.h"

namespace carbench::batch {

namespace fs = std::filesystem;
using core::Json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct DefaultTolerance {
  const char* metric;
  Direction direction;
  double abs;
  double rel;
};

// The built-in tolerances. abs is about the run-to-run spread seen between compilers and
// sanitizer builds plus what a user would not call a change; rel scales it for large values.
constexpr DefaultTolerance kDefaults[] = {
    {"lateral_rms_m", Direction::kLowerIsBetter, 0.002, 0.10},
    {"lateral_max_m", Direction::kLowerIsBetter, 0.005, 0.15},
    {"lateral_rms_est_m", Direction::kLowerIsBetter, 0.002, 0.10},
    {"yaw_rms_rad", Direction::kLowerIsBetter, 0.005, 0.10},
    {"yaw_max_rad", Direction::kLowerIsBetter, 0.01, 0.15},
    {"cmd_jitter_std_rad_s", Direction::kLowerIsBetter, 0.01, 0.10},
    {"cmd_jitter_excess_rad_s", Direction::kLowerIsBetter, 0.01, 0.10},
    {"cmd_rate_rms_rad_s2", Direction::kLowerIsBetter, 0.05, 0.15},
    {"est_position_rms_m", Direction::kLowerIsBetter, 0.002, 0.10},
    {"est_yaw_rms_rad", Direction::kLowerIsBetter, 0.005, 0.10},
    {"est_yaw_final_rad", Direction::kLowerIsBetter, 0.01, 0.20},
    {"completed", Direction::kHigherIsBetter, 0.0, 0.0},
    {"duration_s", Direction::kInformational, 0.0, 0.0},
    {"collisions", Direction::kLowerIsBetter, 0.0, 0.0},
    {"saturation_fraction", Direction::kLowerIsBetter, 0.02, 0.20},
    {"progress_m", Direction::kHigherIsBetter, 0.05, 0.02},
    {"cmd_dropped_fraction", Direction::kLowerIsBetter, 0.02, 0.10},
    {"cmd_age_mean_s", Direction::kLowerIsBetter, 0.005, 0.10},
    // Navigation (per case; in a sweep the outcomes are gated as rates, see kRateMetrics).
    {"nav_success", Direction::kHigherIsBetter, 0.0, 0.0},
    {"nav_collision", Direction::kLowerIsBetter, 0.0, 0.0},
    {"nav_timeout", Direction::kLowerIsBetter, 0.0, 0.0},
    {"nav_stuck", Direction::kLowerIsBetter, 0.0, 0.0},
    {"nav_no_path", Direction::kLowerIsBetter, 0.0, 0.0},
    {"nav_time_s", Direction::kLowerIsBetter, 0.5, 0.10},
    {"nav_recoveries", Direction::kLowerIsBetter, 1.0, 0.5},
    {"nav_score_2ot", Direction::kHigherIsBetter, 0.02, 0.05},
    {"nav_score_4ot", Direction::kHigherIsBetter, 0.01, 0.05},
    {"nav_reference_length_m", Direction::kInformational, 0.0, 0.0},  // a property of the world
    {"path_length_m", Direction::kLowerIsBetter, 0.1, 0.05},
    {"min_clearance_m", Direction::kHigherIsBetter, 0.01, 0.20},
    // SLAM and AMCL.
    {"ate_rmse_m", Direction::kLowerIsBetter, 0.001, 0.15},
    {"rpe_trans_rmse_m", Direction::kLowerIsBetter, 0.0005, 0.15},
    {"rpe_rot_rmse_rad", Direction::kLowerIsBetter, 0.001, 0.15},
    {"loop_closures", Direction::kHigherIsBetter, 1.0, 0.20},
    {"loop_closure_precision", Direction::kHigherIsBetter, 0.0, 0.0},
    {"map_iou", Direction::kHigherIsBetter, 0.02, 0.05},
    {"amcl_position_rms_m", Direction::kLowerIsBetter, 0.002, 0.15},
    {"amcl_yaw_rms_rad", Direction::kLowerIsBetter, 0.002, 0.15},
    {"amcl_converged_s", Direction::kLowerIsBetter, 0.5, 0.20},
    // Real data (carbench posegraph / eval-relations --result): the optimum of a fixed graph, and
    // relation errors (Kuemmerle et al. 2009) of a SLAM run on a public log against its reference.
    {"posegraph_chi2", Direction::kLowerIsBetter, 1e-3, 0.001},
    {"posegraph_converged", Direction::kHigherIsBetter, 0.0, 0.0},
    {"posegraph_iterations", Direction::kInformational, 0.0, 0.0},
    {"rel_local_trans_m", Direction::kLowerIsBetter, 0.0005, 0.05},
    {"rel_local_rot_rad", Direction::kLowerIsBetter, 0.0002, 0.05},
    {"rel_global_trans_m", Direction::kLowerIsBetter, 0.01, 0.15},
    {"rel_global_rot_rad", Direction::kLowerIsBetter, 0.002, 0.15},
    {"loop_precision", Direction::kHigherIsBetter, 0.01, 0.0},
};

// In a sweep these 0/1 outcomes are gated as rates over the cases (with "criteria", the pass
// rate): a case that changes outcome is listed, and the rate fails when it drops by more than
// kRateZ binomial standard errors for the number of cases.
constexpr double kRateZ = 2.0;
const std::set<std::string> kRateMetrics = {"criteria", "completed", "nav_success", "nav_collision",
                                            "nav_timeout", "nav_stuck", "nav_no_path"};

std::optional<Direction> parseDirection(const std::string& s) {
  if (s == "lower_is_better") return Direction::kLowerIsBetter;
  if (s == "higher_is_better") return Direction::kHigherIsBetter;
  if (s == "two_sided") return Direction::kTwoSided;
  if (s == "informational") return Direction::kInformational;
  return std::nullopt;
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string knownMetricList(const GateConfig& c) {
  std::vector<std::string> names;
  for (const auto& [k, v] : c.metrics) names.push_back(k);
  return joinNames(names);
}

// Small slack so a value exactly at the limit is not a regression through rounding.
double slack(double baseline) { return 1e-12 * std::max(1.0, std::abs(baseline)); }

std::string pct(double v) { return fmt::format("{:g}%", v * 100.0); }

std::string toleranceText(const Tolerance& t) {
  return fmt::format("max(abs {:g}, rel {})", t.abs, pct(t.rel));
}

std::string relativeChange(double baseline, double current) {
  if (!std::isfinite(baseline) || !std::isfinite(current) || baseline == 0.0) return "";
  return fmt::format(" ({:+.1f}%)", (current - baseline) / std::abs(baseline) * 100.0);
}

// A metric value from result.json: a number, or null (a NaN written by the runner).
std::optional<double> metricValue(const Json& metrics, const std::string& name, const std::string& where) {
  auto it = metrics.find(name);
  if (it == metrics.end()) return std::nullopt;
  if (it->is_null()) return kNaN;
  if (!it->is_number()) throw core::ConfigError(fmt::format("{}: metrics.{} is not a number", where, name));
  return it->get<double>();
}

const Json& resultMetrics(const CaseRecord& c, const std::string& where) {
  if (!c.result.is_object()) throw core::ConfigError(fmt::format("{}: the result is not a JSON object", where));
  auto it = c.result.find("metrics");
  if (it == c.result.end() || !it->is_object()) {
    throw core::ConfigError(fmt::format("{}: the result has no \"metrics\" object", where));
  }
  return *it;
}

bool resultPass(const CaseRecord& c, const std::string& where) {
  auto it = c.result.find("pass");
  if (it == c.result.end() || !it->is_boolean()) {
    throw core::ConfigError(fmt::format("{}: the result has no boolean \"pass\"", where));
  }
  return it->get<bool>();
}

std::string stringField(const Json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end() || !it->is_string()) return "";
  return it->get<std::string>();
}

// What made a case fail: its failed criteria and the run's reason.
std::string failureText(const CaseRecord& c) {
  std::vector<std::string> parts;
  if (scenario::runStatusOf(c.result) == scenario::RunStatus::kFailed) {
    const std::string reason = stringField(c.result, "reason");
    parts.push_back("run failed" + (reason.empty() ? "" : ": " + reason));
  }
  auto crit = c.result.find("criteria");
  if (crit != c.result.end() && crit->is_array()) {
    for (const auto& k : *crit) {
      if (!k.is_object() || k.value("pass", true)) continue;
      const auto expected = k.find("expected");
      const auto actual = k.find("actual");
      parts.push_back(fmt::format("{} {} {}: actual {}", k.value("metric", std::string("?")), k.value("op", std::string("?")),
                                  expected != k.end() && expected->is_number() ? fmt::format("{:g}", expected->get<double>()) : "?",
                                  actual != k.end() && actual->is_number() ? formatValue(actual->get<double>()) : "nan"));
    }
  }
  if (parts.empty()) parts.push_back("pass is false");
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : "; ") + p;
  return out;
}

std::string kindName(const std::string& kind) { return kind == "run" ? "scenario" : kind; }

std::map<std::string, const CaseRecord*> indexCases(const ResultsFolder& f) {
  std::map<std::string, const CaseRecord*> out;
  for (const auto& c : f.cases) {
    if (!out.emplace(c.id, &c).second) {
      throw core::ConfigError(fmt::format("{}: case id {} appears twice", f.path, c.id));
    }
  }
  return out;
}

ResultsFolder loadFolder(const std::string& dir) {
  try {
    return loadResultsFolder(dir);
  } catch (const Json::exception& e) {
    // A file that parses but has the wrong shape (a number where a name belongs).
    throw core::ConfigError(fmt::format("{}: malformed result folder: {}", dir, e.what()));
  }
}

}  // namespace

const char* directionName(Direction d) {
  switch (d) {
    case Direction::kLowerIsBetter: return "lower_is_better";
    case Direction::kHigherIsBetter: return "higher_is_better";
    case Direction::kTwoSided: return "two_sided";
    case Direction::kInformational: return "informational";
  }
  return "?";
}

const char* verdictName(Verdict v) {
  switch (v) {
    case Verdict::kOk: return "ok";
    case Verdict::kRegressed: return "regressed";
    case Verdict::kImproved: return "improved";
    case Verdict::kMissing: return "missing";
    case Verdict::kCriteriaFailed: return "criteria_failed";
  }
  return "?";
}

double Tolerance::allowed(double baseline) const { return std::max(abs, rel * std::abs(baseline)); }

bool GateConfig::gated(const std::string& metric) const {
  if (ignore.count(metric) != 0) return false;
  auto it = metrics.find(metric);
  return it != metrics.end() && it->second.direction != Direction::kInformational;
}

const std::set<std::string>& nonMetricFields() {
  static const std::set<std::string> fields = {"wall_time_s", "real_time_factor", "sim_time_s"};
  return fields;
}

GateConfig defaultGateConfig() {
  GateConfig c;
  for (const auto& d : kDefaults) c.metrics[d.metric] = Tolerance{d.abs, d.rel, d.direction};
  // A metric added to the scorer without a default here is shown nowhere until it gets one.
  for (const auto& m : scenario::criterionMetrics()) {
    c.metrics.try_emplace(m, Tolerance{0.0, 0.0, Direction::kInformational});
  }
  return c;
}

GateConfig parseGateConfig(const Json& object, const std::string& source) {
  GateConfig c = defaultGateConfig();
  c.source = source;
  if (!object.is_object()) throw core::ConfigError(fmt::format("{}: expected a JSON object", source));
  for (const auto& [key, value] : object.items()) {
    if (key == "description") {
      if (!value.is_string()) throw core::ConfigError(fmt::format("{}: description: expected a string", source));
    } else if (key == "metrics") {
      if (!value.is_object()) throw core::ConfigError(fmt::format("{}: metrics: expected an object of metric names", source));
    } else if (key == "ignore") {
      if (!value.is_array()) throw core::ConfigError(fmt::format("{}: ignore: expected an array of metric names", source));
    } else {
      throw core::ConfigError(fmt::format("{}: {}: unknown key (allowed: description, metrics, ignore)", source, key));
    }
  }
  if (object.contains("metrics")) {
    for (const auto& [name, spec] : object["metrics"].items()) {
      const std::string where = fmt::format("{}: metrics.{}", source, name);
      auto it = c.metrics.find(name);
      if (it == c.metrics.end()) {
        throw core::ConfigError(fmt::format("{}: unknown metric (known: {})", where, knownMetricList(c)));
      }
      if (!spec.is_object()) throw core::ConfigError(fmt::format("{}: expected an object {{\"abs\", \"rel\", \"direction\"}}", where));
      Tolerance t = it->second;
      bool has_direction = false, has_amount = false;
      for (const auto& [key, value] : spec.items()) {
        if (key == "abs" || key == "rel") {
          if (!value.is_number() || !std::isfinite(value.get<double>()) || value.get<double>() < 0.0) {
            throw core::ConfigError(fmt::format("{}.{}: expected a non-negative number", where, key));
          }
          (key == "abs" ? t.abs : t.rel) = value.get<double>();
          has_amount = true;
        } else if (key == "direction") {
          const auto d = value.is_string() ? parseDirection(value.get<std::string>()) : std::nullopt;
          if (!d) {
            throw core::ConfigError(fmt::format(
                "{}.direction: expected one of lower_is_better, higher_is_better, two_sided, informational", where));
          }
          t.direction = *d;
          has_direction = true;
        } else {
          throw core::ConfigError(fmt::format("{}.{}: unknown key (allowed: abs, rel, direction)", where, key));
        }
      }
      if (has_amount && !has_direction && t.direction == Direction::kInformational) {
        throw core::ConfigError(
            fmt::format("{}: informational by default; give a \"direction\" to gate it", where));
      }
      it->second = t;
    }
  }
  if (object.contains("ignore")) {
    const Json& ignore = object["ignore"];
    for (std::size_t i = 0; i < ignore.size(); ++i) {
      const std::string where = fmt::format("{}: ignore[{}]", source, i);
      if (!ignore[i].is_string()) throw core::ConfigError(fmt::format("{}: expected a metric name", where));
      const std::string name = ignore[i].get<std::string>();
      if (c.metrics.count(name) == 0 && nonMetricFields().count(name) == 0) {
        throw core::ConfigError(fmt::format("{}: unknown metric {} (known: {})", where, name, knownMetricList(c)));
      }
      if (object.contains("metrics") && object["metrics"].contains(name)) {
        throw core::ConfigError(fmt::format("{}: {} also has tolerances under metrics", where, name));
      }
      c.ignore.insert(name);
    }
  }
  return c;
}

GateConfig loadGateConfig(const std::string& file) { return parseGateConfig(core::loadJsonFile(file), file); }

Verdict compareMetric(double baseline, double current, const Tolerance& t, double* limit) {
  if (limit != nullptr) *limit = kNaN;
  if (t.direction == Direction::kInformational) return Verdict::kOk;
  const bool b_ok = std::isfinite(baseline), c_ok = std::isfinite(current);
  if (!b_ok || !c_ok) {
    if (!b_ok && !c_ok) return Verdict::kOk;
    return c_ok ? Verdict::kImproved : Verdict::kRegressed;
  }
  const double allowed = t.allowed(baseline);
  const double eps = slack(baseline);
  switch (t.direction) {
    case Direction::kLowerIsBetter:
      if (limit != nullptr) *limit = baseline + allowed;
      if (current > baseline + allowed + eps) return Verdict::kRegressed;
      if (current < baseline - allowed - eps) return Verdict::kImproved;
      return Verdict::kOk;
    case Direction::kHigherIsBetter:
      if (limit != nullptr) *limit = baseline - allowed;
      if (current < baseline - allowed - eps) return Verdict::kRegressed;
      if (current > baseline + allowed + eps) return Verdict::kImproved;
      return Verdict::kOk;
    case Direction::kTwoSided:
      if (limit != nullptr) *limit = baseline + allowed;
      return std::abs(current - baseline) > allowed + eps ? Verdict::kRegressed : Verdict::kOk;
    case Direction::kInformational: break;
  }
  return Verdict::kOk;
}

std::optional<double> GateRow::delta() const {
  if (!baseline || !current || !std::isfinite(*baseline) || !std::isfinite(*current)) return std::nullopt;
  return *current - *baseline;
}

std::size_t GateReport::count(Verdict v) const {
  return static_cast<std::size_t>(std::count_if(rows.begin(), rows.end(), [v](const GateRow& r) { return r.verdict == v; }));
}

bool GateReport::pass() const {
  return count(Verdict::kRegressed) == 0 && count(Verdict::kCriteriaFailed) == 0 && count(Verdict::kMissing) == 0;
}

int GateReport::exitCode() const {
  if (count(Verdict::kMissing) > 0) return 2;
  return pass() ? 0 : 1;
}

std::string formatValue(const std::optional<double>& v) {
  if (!v) return "-";
  if (!std::isfinite(*v)) return "nan";
  return fmt::format("{:.5g}", *v);
}

namespace {

// Throws when the two folders cannot be compared; warns when the sweep itself changed.
void checkComparable(const ResultsFolder& current, const ResultsFolder& baseline, GateReport& rep) {
  if (current.kind != baseline.kind) {
    throw core::ConfigError(fmt::format("{} is a {} folder but the baseline {} is a {} folder", current.path, current.kind,
                                        baseline.path, baseline.kind));
  }
  if (current.name != baseline.name) {
    throw core::ConfigError(fmt::format("the baseline {} is from {} '{}' but {} is {} '{}': gate against a baseline of the same {}",
                                        baseline.path, kindName(baseline.kind), baseline.name, current.path,
                                        kindName(current.kind), current.name, kindName(current.kind)));
  }
  if (current.kind == "sweep") {
    const std::string a = stringField(baseline.meta, "sweep_sha256"), b = stringField(current.meta, "sweep_sha256");
    if (!a.empty() && !b.empty() && a != b) {
      rep.warnings.push_back(fmt::format("sweep {}: sweep_sha256 differs from the baseline's (the sweep itself changed)", current.name));
    }
  }
}

// The row of a case that only one of the two folders has.
GateRow missingCaseRow(const CaseRecord& c, std::string message) {
  GateRow row;
  row.group = c.group;
  row.case_id = c.id;
  row.metric = "*";
  row.verdict = Verdict::kMissing;
  row.message = std::move(message);
  return row;
}

// In a sweep, a case's 0/1 outcome that changed is listed, not failed: the rate over the sweep
// (rateRow) decides.
void asOutcomeChange(GateRow& row) {
  if (row.verdict != Verdict::kRegressed && row.verdict != Verdict::kImproved && row.verdict != Verdict::kCriteriaFailed) return;
  if (row.baseline && row.current && *row.baseline == *row.current) {
    row.verdict = Verdict::kOk;  // failed its criteria in the baseline too
    return;
  }
  row.verdict = Verdict::kOk;
  row.message = fmt::format("outcome changed: {} -> {} (gated as a rate over the sweep)", formatValue(row.baseline),
                            formatValue(row.current));
}

// The row that fails a case whose scenario changed (--strict-config).
GateRow configChangedRow(const CaseRecord& c, const std::string& what) {
  GateRow row;
  row.group = c.group;
  row.case_id = c.id;
  row.metric = "config_sha256";
  row.verdict = Verdict::kRegressed;
  row.message = what + " and the baseline was not re-recorded (--strict-config): run carbench baseline update "
                       "and commit the baseline with the change";
  return row;
}

// What differs between a case and its baseline besides the metrics.
void caseWarnings(const CaseRecord& c, const CaseRecord& b, bool base_pass, const GateConfig& config, GateReport& rep) {
  const std::string bh = stringField(b.result, "config_sha256"), ch = stringField(c.result, "config_sha256");
  if (bh != ch) {
    const std::string what = fmt::format("the scenario changed: config_sha256 {} -> {}", bh.empty() ? "none" : bh.substr(0, 12),
                                         ch.empty() ? "none" : ch.substr(0, 12));
    if (config.strict_config) {
      rep.rows.push_back(configChangedRow(c, what));
    } else {
      rep.warnings.push_back(fmt::format("case {}: config_sha256 differs from the baseline's ({})", c.id, what));
    }
  }
  const std::string bv = stringField(b.result, "version"), cv = stringField(c.result, "version");
  if (bv != cv) {
    rep.warnings.push_back(fmt::format("case {}: version differs from the baseline's: {} -> {}", c.id,
                                       bv.empty() ? "none" : bv, cv.empty() ? "none" : cv));
  }
  if (b.seed != c.seed) {
    rep.warnings.push_back(fmt::format("case {}: seed differs from the baseline's: {} -> {}", c.id, b.seed, c.seed));
  }
  // In a sweep, failing cases are part of what is measured (a success rate): not a warning.
  if (!base_pass && rep.kind != "sweep") rep.warnings.push_back(fmt::format("case {}: the baseline itself fails its criteria", c.id));
}

GateRow criteriaRow(const CaseRecord& c, bool base_pass, bool cur_pass) {
  GateRow crit;
  crit.group = c.group;
  crit.case_id = c.id;
  crit.metric = "criteria";
  crit.baseline = base_pass ? 1.0 : 0.0;
  crit.current = cur_pass ? 1.0 : 0.0;
  crit.verdict = cur_pass ? Verdict::kOk : Verdict::kCriteriaFailed;
  if (!cur_pass) crit.message = "criteria failed: " + failureText(c);
  return crit;
}

// The known metrics, then the extra ones either result has that the gate file names; the
// extra ones it does not name go to `unknown`.
std::vector<std::string> metricsToCompare(const Json& bm, const Json& cm, const GateConfig& config, std::set<std::string>& unknown) {
  // The metrics either side has (a tracking run, a navigation or localization run and the
  // real-data results of posegraph / eval-relations --result have different sets), known ones
  // in the scorer's order first; one side without a metric the other has is "missing".
  std::set<std::string> present;
  for (const Json* m : {&bm, &cm}) {
    for (const auto& [k, v] : m->items()) present.insert(k);
  }
  std::vector<std::string> names;
  for (const auto& k : scenario::metricNames()) {
    if (present.erase(k) != 0) names.push_back(k);
  }
  for (const auto& k : present) {
    if (config.metrics.count(k) == 0) {
      unknown.insert(k);
    } else {
      names.push_back(k);
    }
  }
  return names;
}

// Expected vs actual for a row that regressed or improved (empty for the others).
std::string verdictMessage(const std::string& name, const GateRow& row, const Tolerance& t) {
  const std::string actual = formatValue(row.current) + relativeChange(*row.baseline, *row.current);
  if (row.verdict == Verdict::kRegressed) {
    if (!std::isfinite(row.limit)) {
      return fmt::format("{} regressed: expected a finite value (baseline {}), actual {}", name, formatValue(row.baseline), actual);
    }
    if (t.direction == Direction::kTwoSided) {
      return fmt::format("{} changed: expected {} +- {} (baseline +- {}), actual {}", name, formatValue(row.baseline),
                         formatValue(t.allowed(*row.baseline)), toleranceText(t), actual);
    }
    const bool lower = t.direction == Direction::kLowerIsBetter;
    return fmt::format("{} regressed: expected {} {} (baseline {} {} {}), actual {}", name, lower ? "<=" : ">=",
                       formatValue(row.limit), formatValue(row.baseline), lower ? "+" : "-", toleranceText(t), actual);
  }
  if (row.verdict == Verdict::kImproved) return fmt::format("{} improved: {} -> {}", name, formatValue(row.baseline), actual);
  return "";
}

// The two sides of one case: where each stands (for messages), its metrics and its pass.
struct CaseSide {
  std::string where;
  const Json& metrics;
  bool pass;
};

GateRow metricRow(const CaseRecord& c, const std::string& name, const CaseSide& base, const CaseSide& cur,
                  const GateConfig& config) {
  GateRow row;
  row.group = c.group;
  row.case_id = c.id;
  row.metric = name;
  row.baseline = metricValue(base.metrics, name, base.where);
  row.current = metricValue(cur.metrics, name, cur.where);
  row.tolerance = config.metrics.at(name);
  if (!row.baseline || !row.current) {
    row.verdict = Verdict::kMissing;
    row.message = fmt::format("{} is missing in the {} result of case {}", name, row.baseline ? "current" : "baseline", c.id);
    row.limit = kNaN;
    return row;
  }
  row.verdict = compareMetric(*row.baseline, *row.current, *row.tolerance, &row.limit);
  row.message = verdictMessage(name, row, *row.tolerance);
  return row;
}

// The warnings, the criteria row and one row per gated metric of a case both folders have.
void gateCase(const CaseRecord& c, const CaseRecord& b, const std::string& current_path, const std::string& baseline_path,
              const GateConfig& config, GateReport& rep, std::set<std::string>& unknown) {
  const std::string cur_where = fmt::format("{}: case {}", current_path, c.id);
  const std::string base_where = fmt::format("{}: case {}", baseline_path, b.id);
  const Json& cm = resultMetrics(c, cur_where);
  const Json& bm = resultMetrics(b, base_where);
  const CaseSide cur{cur_where, cm, resultPass(c, cur_where)};
  const CaseSide base{base_where, bm, resultPass(b, base_where)};
  caseWarnings(c, b, base.pass, config, rep);
  const bool as_rates = rep.kind == "sweep";
  rep.rows.push_back(criteriaRow(c, base.pass, cur.pass));
  if (as_rates) asOutcomeChange(rep.rows.back());
  for (const auto& name : metricsToCompare(base.metrics, cur.metrics, config, unknown)) {
    if (!config.gated(name)) continue;
    rep.rows.push_back(metricRow(c, name, base, cur, config));
    if (as_rates && kRateMetrics.count(name) != 0) asOutcomeChange(rep.rows.back());
  }
}

// The rate of `metric` over the cases both sides have, against a binomial tolerance: the drop
// (or rise, for a lower-is-better outcome) allowed is kRateZ standard errors of a rate over n
// cases, sqrt(p (1 - p) / n) with p = (k + 1) / (n + 2) from the baseline's k of n (so that a
// baseline of 0 or n cases still allows for chance).
std::optional<GateRow> rateRow(const std::string& metric, const GateReport& rep, const GateConfig& config) {
  double kb = 0.0, kc = 0.0;
  std::size_t n = 0;
  std::vector<std::string> changed;
  for (const auto& row : rep.rows) {
    if (row.metric != metric || row.case_id == "*" || !row.baseline || !row.current) continue;
    ++n;
    kb += *row.baseline;
    kc += *row.current;
    if (*row.baseline != *row.current) changed.push_back(fmt::format("{} ({:g} -> {:g})", row.case_id, *row.baseline, *row.current));
  }
  if (n == 0) return std::nullopt;
  const double p = (kb + 1.0) / (static_cast<double>(n) + 2.0);
  const Direction dir = metric == "criteria" ? Direction::kHigherIsBetter : config.metrics.at(metric).direction;
  GateRow row;
  row.group = rep.name;
  row.case_id = "(rate)";
  row.metric = metric;
  row.baseline = kb / static_cast<double>(n);
  row.current = kc / static_cast<double>(n);
  row.tolerance = Tolerance{kRateZ * std::sqrt(p * (1.0 - p) / static_cast<double>(n)), 0.0, dir};
  row.verdict = compareMetric(*row.baseline, *row.current, *row.tolerance, &row.limit);
  row.message = fmt::format("{} rate {:.4g} -> {:.4g} ({:g} -> {:g} of {} cases; allowed {:.4g} = {:g} binomial standard errors){}",
                            metric, *row.baseline, *row.current, kb, kc, n, row.tolerance->abs, kRateZ,
                            changed.empty() ? "" : "; changed: " + joinNames(changed));
  return row;
}

void rateRows(const GateConfig& config, GateReport& rep) {
  for (const auto& metric : kRateMetrics) {
    if (metric != "criteria" && !config.gated(metric)) continue;
    if (auto row = rateRow(metric, rep, config)) rep.rows.push_back(*row);
  }
}

void summaryWarnings(const std::set<std::string>& unknown, GateReport& rep) {
  for (const auto& u : unknown) {
    rep.warnings.push_back(fmt::format("metric {} is unknown to this carbench version: not gated", u));
  }
  if (!rep.missing_in_current.empty()) {
    rep.warnings.push_back(fmt::format("missing in the current results: {}", joinNames(rep.missing_in_current)));
  }
  if (!rep.missing_in_baseline.empty()) {
    rep.warnings.push_back(fmt::format("missing in the baseline: {}", joinNames(rep.missing_in_baseline)));
  }
}


// The distinct "commit" fields of a folder's results, joined with ",".
std::string commitsOf(const ResultsFolder& f) {
  std::set<std::string> commits;
  for (const auto& c : f.cases) {
    const std::string s = stringField(c.result, "commit");
    commits.insert(s.empty() ? "none" : s);
  }
  return commits.empty() ? "none" : joinNames(std::vector<std::string>(commits.begin(), commits.end()));
}

}  // namespace

GateReport gateResults(const ResultsFolder& current, const ResultsFolder& baseline, const GateConfig& config) {
  GateReport rep;
  rep.baseline_commit = commitsOf(baseline);
  rep.current_commit = commitsOf(current);
  rep.baseline_path = baseline.path;
  rep.current_path = current.path;
  rep.kind = current.kind;
  rep.name = current.name;
  rep.gate_file = config.source;
  checkComparable(current, baseline, rep);
  const auto base_index = indexCases(baseline);
  const auto cur_index = indexCases(current);

  // Metrics in the results that this version does not know: shown nowhere, said once.
  std::set<std::string> unknown;
  for (const auto& c : current.cases) {
    auto bit = base_index.find(c.id);
    if (bit != base_index.end()) {
      gateCase(c, *bit->second, current.path, baseline.path, config, rep, unknown);
      continue;
    }
    rep.missing_in_baseline.push_back(c.id);
    rep.rows.push_back(missingCaseRow(
        c, fmt::format("case {} is not in the baseline {} (a new case: update the baseline)", c.id, baseline.path)));
  }
  for (const auto& b : baseline.cases) {
    if (cur_index.count(b.id) != 0) continue;
    rep.missing_in_current.push_back(b.id);
    rep.rows.push_back(
        missingCaseRow(b, fmt::format("case {} of the baseline is missing in {} (not run, or renamed)", b.id, current.path)));
  }
  if (rep.kind == "sweep") rateRows(config, rep);
  summaryWarnings(unknown, rep);
  return rep;
}

GateReport gateFolders(const std::string& current_dir, const std::string& baseline_dir, const GateConfig& config) {
  const ResultsFolder baseline = loadFolder(baseline_dir);
  const ResultsFolder current = loadFolder(current_dir);
  const fs::path meta = fs::path(baseline_dir) / "baseline.json";
  if (core::pathExists(meta)) {
    const Json j = core::loadJsonFile(meta.string());
    if (!j.is_object()) throw core::ConfigError(fmt::format("{}: expected a JSON object", meta.string()));
    if (j.contains("suite") && (!j["suite"].is_string() || j["suite"].get<std::string>() != baseline.name)) {
      throw core::ConfigError(fmt::format("{}: suite: does not match the folder's {} '{}'", meta.string(),
                                          kindName(baseline.kind), baseline.name));
    }
    if (j.contains("cases")) {
      if (!j["cases"].is_object()) throw core::ConfigError(fmt::format("{}: cases: expected an object", meta.string()));
      for (const auto& [id, v] : j["cases"].items()) {
        const bool found = std::any_of(baseline.cases.begin(), baseline.cases.end(), [&](const CaseRecord& c) { return c.id == id; });
        if (!found) {
          throw core::ConfigError(fmt::format("{}: cases.{}: no such case in the baseline folder", meta.string(), id));
        }
      }
    }
  }
  return gateResults(current, baseline, config);
}

Json gateJson(const GateReport& r) {
  auto number = [](const std::optional<double>& v) -> Json {
    if (!v || !std::isfinite(*v)) return nullptr;
    return *v;
  };
  Json rows = Json::array();
  for (const auto& row : r.rows) {
    Json tol = nullptr;
    if (row.tolerance) {
      tol = {{"abs", row.tolerance->abs},
             {"rel", row.tolerance->rel},
             {"direction", directionName(row.tolerance->direction)},
             {"limit", number(row.limit)}};
    }
    rows.push_back({{"case", row.case_id},
                    {"metric", row.metric},
                    {"baseline", number(row.baseline)},
                    {"current", number(row.current)},
                    {"delta", number(row.delta())},
                    {"tolerance", tol},
                    {"verdict", verdictName(row.verdict)},
                    {"group", row.group},
                    {"message", row.message}});
  }
  Json summary = Json::object();
  for (Verdict v : {Verdict::kOk, Verdict::kRegressed, Verdict::kImproved, Verdict::kMissing, Verdict::kCriteriaFailed}) {
    summary[verdictName(v)] = r.count(v);
  }
  return {{"baseline", r.baseline_path},
          {"current", r.current_path},
          {"pass", r.pass()},
          {"warnings", r.warnings},
          {"commits", {{"baseline", r.baseline_commit}, {"current", r.current_commit}}},
          {"rows", rows},
          {"kind", r.kind},
          {"name", r.name},
          {"gate_file", r.gate_file.empty() ? Json(nullptr) : Json(r.gate_file)},
          {"summary", summary},
          {"exit_code", r.exitCode()}};
}

namespace {

std::string deltaText(const GateRow& row) {
  const auto d = row.delta();
  if (!d) return "-";
  if (*d == 0.0) return "0";
  return fmt::format("{:+.4g}", *d) + relativeChange(*row.baseline, *row.current);
}

std::string summaryLine(const GateReport& r) {
  return fmt::format("{} regressed, {} criteria_failed, {} missing, {} improved, {} ok ({} checks)", r.count(Verdict::kRegressed),
                     r.count(Verdict::kCriteriaFailed), r.count(Verdict::kMissing), r.count(Verdict::kImproved),
                     r.count(Verdict::kOk), r.rows.size());
}

bool isFailure(Verdict v) { return v == Verdict::kRegressed || v == Verdict::kCriteriaFailed || v == Verdict::kMissing; }

std::string mdCell(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (ch == '|') {
      out += "\\|";
    } else if (ch == '\n') {
      out += "<br>";
    } else {
      out += ch;
    }
  }
  return out;
}

std::string mdCode(const std::string& s) { return "`" + s + "`"; }

}  // namespace

std::string gateTable(const GateReport& r, bool brief) {
  std::vector<std::array<std::string, 6>> lines;
  lines.push_back({"case", "metric", "baseline", "current", "delta", "verdict"});
  for (const auto& row : r.rows) {
    if (brief && row.verdict == Verdict::kOk) continue;
    lines.push_back({row.case_id, row.metric, formatValue(row.baseline), formatValue(row.current), deltaText(row),
                     verdictName(row.verdict)});
  }
  std::array<std::size_t, 6> width{};
  for (const auto& l : lines) {
    for (std::size_t i = 0; i < l.size(); ++i) width[i] = std::max(width[i], l[i].size());
  }
  std::string out;
  for (const auto& l : lines) {
    if (lines.size() == 1) break;  // nothing to show (a brief table of a clean gate)
    out += fmt::format("{:<{}}  {:<{}}  {:>{}}  {:>{}}  {:>{}}  {}\n", l[0], width[0], l[1], width[1], l[2], width[2], l[3],
                       width[3], l[4], width[4], l[5]);
  }
  for (const auto& row : r.rows) {
    if (isFailure(row.verdict)) out += fmt::format("{}: {}\n", row.case_id, row.message);
  }
  out += fmt::format("gate {} {}: {} — {} (baseline {})\n", kindName(r.kind), r.name, r.pass() ? "PASS" : "FAIL",
                     summaryLine(r), r.baseline_path);
  out += fmt::format("code: baseline run at commit {}, current at commit {}\n", r.baseline_commit, r.current_commit);
  return out;
}

std::string gateMarkdown(const GateReport& r) {
  constexpr std::size_t kMaxRows = 300;  // a pull-request comment holds 65536 characters
  std::string md;
  md += fmt::format("## carbench gate: {} — {} `{}`\n\n", r.pass() ? "PASS" : "FAIL", kindName(r.kind), r.name);
  md += fmt::format("**{}**\n\n", summaryLine(r));
  md += fmt::format("Current {} against baseline {}{}.\n\n", mdCode(r.current_path), mdCode(r.baseline_path),
                    r.gate_file.empty() ? "" : " with gate file " + mdCode(r.gate_file));
  md += fmt::format("Code: baseline run at commit {}, current at commit {}.\n\n", mdCode(r.baseline_commit),
                    mdCode(r.current_commit));

  std::vector<const GateRow*> failures, improved;
  for (const auto& row : r.rows) {
    if (isFailure(row.verdict)) failures.push_back(&row);
    if (row.verdict == Verdict::kImproved) improved.push_back(&row);
  }
  // Missing first (the comparison itself is incomplete), then failed criteria, then regressions.
  auto rank = [](Verdict v) { return v == Verdict::kMissing ? 0 : v == Verdict::kCriteriaFailed ? 1 : 2; };
  std::stable_sort(failures.begin(), failures.end(),
                   [&](const GateRow* a, const GateRow* b) { return rank(a->verdict) < rank(b->verdict); });

  auto table = [&](const std::vector<const GateRow*>& rows, bool details) {
    std::string t = details ? "| case | metric | baseline | current | delta | limit | verdict | details |\n"
                              "|---|---|---:|---:|---:|---:|---|---|\n"
                            : "| case | metric | baseline | current | delta | verdict |\n|---|---|---:|---:|---:|---|\n";
    std::size_t n = 0;
    for (const GateRow* row : rows) {
      if (++n > kMaxRows) {
        t += fmt::format("\n… and {} more (see gate.json)\n", rows.size() - kMaxRows);
        break;
      }
      const std::string verdict = isFailure(row->verdict) ? fmt::format("**{}**", verdictName(row->verdict)) : verdictName(row->verdict);
      if (details) {
        const std::string limit = row->tolerance ? formatValue(row->limit) : "-";
        t += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", mdCell(row->case_id), mdCell(row->metric),
                         formatValue(row->baseline), formatValue(row->current), deltaText(*row), limit, verdict,
                         mdCell(row->message));
      } else {
        t += fmt::format("| {} | {} | {} | {} | {} | {} |\n", mdCell(row->case_id), mdCell(row->metric),
                         formatValue(row->baseline), formatValue(row->current), deltaText(*row), verdict);
      }
    }
    return t + "\n";
  };

  if (!failures.empty()) {
    md += fmt::format("### Regressions ({})\n\n", failures.size());
    md += table(failures, true);
  } else {
    md += "No regressions.\n\n";
  }
  if (!r.warnings.empty()) {
    md += "### Warnings\n\n";
    for (const auto& w : r.warnings) md += "- " + mdCell(w) + "\n";
    md += "\n";
  }
  if (!improved.empty()) {
    md += fmt::format("### Improvements ({})\n\n", improved.size());
    md += table(improved, true);
  }
  std::vector<const GateRow*> all;
  for (const auto& row : r.rows) all.push_back(&row);
  md += fmt::format("<details><summary>All {} checks</summary>\n\n", all.size());
  md += table(all, false);
  md += "</details>\n";
  return md;
}

}  // namespace carbench::batch
