#include "batch/sweep.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <fmt/format.h>

#include "core/assignment.h"
#include "core/error.h"
#include "core/files.h"
#include "core/random.h"
#include "scenario/results.h"

namespace carbench::batch {

namespace fs = std::filesystem;
using core::Json;

namespace {

// Generated values (from/to/steps, random draws) keep 12 significant digits, so 0.04 + 1 * 0.04
// is written 0.08 and matches the same value typed into a list (and gets the same case id).
double round12(double v) { return std::stod(fmt::format("{:.12g}", v)); }

[[noreturn]] void fail(const std::string& file, const std::string& key, const std::string& what) {
  throw core::ConfigError(fmt::format("{}: {}: {}", file, key, what));
}

bool validAxisKey(const std::string& key) {
  return !key.empty() && key.find('=') == std::string::npos && key.front() != '.' && key.back() != '.' &&
         key.find("..") == std::string::npos;
}

// Every key of `entries` must be a scenario key; `section` names them in the error.
template <class M>
void checkKeys(const M& entries, const std::string& section, const core::ParamCheck& check) {
  for (const auto& [k, v] : entries) {
    if (!validAxisKey(k)) check.fail(fmt::format("{}: \"{}\" is not a scenario key like car.motor.tau_s", section, k));
  }
}

// Keys of `axes` must not also be fixed in "set".
template <class M>
void notInSet(const M& axes, const std::map<std::string, Json>& set, const std::string& section, const core::ParamCheck& check) {
  for (const auto& [k, v] : axes) {
    if (set.contains(k)) check.fail(fmt::format("{}.{} is also in \"set\"", section, k));
  }
}

// The values of one grid axis: as listed, or the range's evenly spaced values.
std::vector<Json> axisValues(const GridAxis& axis) {
  if (const auto* list = std::get_if<std::vector<Json>>(&axis)) return *list;
  const GridRange& r = std::get<GridRange>(axis);
  std::vector<Json> values;
  const std::int64_t steps = r.steps.value_or(0);
  for (std::int64_t i = 0; i < steps; ++i) {
    const double v = steps == 1 ? *r.from : *r.from + (*r.to - *r.from) * static_cast<double>(i) / static_cast<double>(steps - 1);
    values.emplace_back(round12(v));
  }
  return values;
}

void checkAxisValues(const std::string& key, const std::vector<Json>& values, const core::ParamCheck& check) {
  if (values.empty()) check.fail(fmt::format("grid.{}: no values: the grid's product would be empty", key));
  for (std::size_t i = 0; i < values.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (values[i] == values[j]) check.fail(fmt::format("grid.{}: value {} is listed twice", key, values[i].dump()));
    }
  }
}

// The seeds of a sweep, or nullopt for each base scenario's own seed.
std::optional<std::vector<std::int64_t>> seedList(const SeedSpec& spec) {
  if (const auto* list = std::get_if<std::vector<std::int64_t>>(&spec)) return *list;
  const auto* range = std::get_if<SeedRange>(&spec);
  if (range == nullptr) return std::nullopt;
  std::vector<std::int64_t> seeds;
  for (auto s = *range->from; s <= *range->to; ++s) seeds.push_back(s);
  return seeds;
}

void checkSeeds(const SeedSpec& spec, const core::ParamCheck& check) {
  const auto seeds = seedList(spec);
  if (!seeds) return;
  if (seeds->empty()) check.fail("seeds must not be empty: the sweep would have no cases");
  std::set<std::int64_t> seen;
  for (std::size_t i = 0; i < seeds->size(); ++i) {
    const auto seed = (*seeds)[i];
    if (seed < 0) check.fail(fmt::format("seeds[{}] = {} is out of range [0, inf]", i, seed));
    if (!seen.insert(seed).second) check.fail(fmt::format("seeds: seed {} is listed twice", seed));
  }
}

struct RandomAxis {
  std::string key;
  std::string dist;  // uniform | log_uniform | normal | choice
  Json args;
};

std::vector<RandomAxis> randomAxes(const SweepFile& spec) {
  std::vector<RandomAxis> axes;
  if (const auto* r = std::get_if<RandomSpec>(&spec.random)) {
    for (const auto& [k, d] : r->axes) {
      const auto [dist, args] = d.given();
      axes.push_back({k, dist, Json(*args)});
    }
  }
  return axes;
}

Json drawValue(const RandomAxis& a, core::RandomStream& rng) {
  if (a.dist == "choice") {
    const auto n = a.args.size();
    auto i = static_cast<std::size_t>(rng.uniform() * static_cast<double>(n));
    return a.args[std::min(i, n - 1)];
  }
  const double p0 = a.args[0].get<double>();
  const double p1 = a.args[1].get<double>();
  if (a.dist == "uniform") return round12(rng.uniform(p0, p1));
  if (a.dist == "log_uniform") return round12(std::exp(rng.uniform(std::log(p0), std::log(p1))));
  return round12(rng.normal(p0, p1));
}

// A base of the sweep: a scenario file and the overrides its suite entry gives it.
struct Base {
  std::string file;
  std::vector<std::string> overrides;
};

std::vector<Base> suiteBases(const std::string& suite_file) {
  std::vector<Base> bases;
  for (const auto& e : scenario::loadSuite(suite_file).entries) bases.push_back({e.file, e.overrides});
  return bases;
}

// A sweep file or a league, read and checked: what to sweep, and over which bases.
struct SweepInput {
  SweepFile spec;
  std::string name;
  std::string base;       // as recorded in sweep.json
  std::string base_kind;  // "scenario" | "suite"
  std::vector<Base> bases;
};

// The scenario or suite a sweep file names, checked to exist and to be of that kind.
std::vector<Base> fileBases(const std::string& file, const SweepFile& spec) {
  const bool is_base = !spec.base.empty();
  const std::string key = is_base ? "base" : "suite";
  const std::string path = (fs::path(file).parent_path() / (is_base ? spec.base : spec.suite)).lexically_normal().string();
  if (!core::isFile(path)) fail(file, key, fmt::format("{} does not exist", path));
  const bool is_suite = scenario::isSuiteFile(path);
  if (is_base && is_suite) fail(file, "base", fmt::format("{} is a suite: write \"suite\": ...", path));
  if (!is_base && !is_suite) fail(file, "suite", fmt::format("{} is not a suite (no \"scenarios\")", path));
  return is_base ? std::vector<Base>{{path, {}}} : suiteBases(path);
}

SweepInput readSweepFile(const std::string& file, const Json& j) {
  SweepInput in;
  core::readParamsInto(in.spec, &j, file);
  in.name = in.spec.name.value_or(fs::path(file).stem().string());
  in.base = in.spec.base.empty() ? in.spec.suite : in.spec.base;
  in.base_kind = in.spec.base.empty() ? "suite" : "scenario";
  in.bases = fileBases(file, in.spec);
  return in;
}

// A league: a suite file with a grid and/or seeds, swept over its own scenarios.
SweepInput readLeague(const std::string& file) {
  const scenario::Suite suite = scenario::loadSuite(file);  // checks "name" as a folder name
  Json axes = Json::object();
  if (!suite.grid.is_null()) axes["grid"] = suite.grid;
  if (!suite.seeds.is_null()) axes["seeds"] = suite.seeds;
  SweepInput in;
  in.spec.axes = core::readParams<SweepAxes>(&axes, file);
  in.spec.description = suite.description;
  in.name = suite.name;
  in.base = fs::path(file).filename().string();
  in.base_kind = "suite";
  for (const auto& e : suite.entries) in.bases.push_back({e.file, e.overrides});
  return in;
}

using GridValues = std::vector<std::pair<std::string, std::vector<Json>>>;  // sorted by key

GridValues gridValues(const SweepAxes& axes) {
  GridValues grid;
  if (const auto* g = std::get_if<Grid>(&axes.grid)) {
    for (const auto& [k, axis] : *g) grid.emplace_back(k, axisValues(axis));
  }
  return grid;
}

// Every combination of the grid's values; the last axis varies fastest.
std::vector<Json> gridProduct(const GridValues& grid) {
  std::vector<Json> combos;
  if (grid.empty()) return combos;
  std::vector<std::size_t> index(grid.size(), 0);
  while (true) {
    Json p = Json::object();
    for (std::size_t a = 0; a < grid.size(); ++a) p[grid[a].first] = grid[a].second[index[a]];
    combos.push_back(p);
    std::size_t a = grid.size();
    while (a > 0 && ++index[a - 1] == grid[a - 1].second.size()) index[--a] = 0;
    if (a == 0) return combos;
  }
}

// The number of cases, counted before any is built: bases x (grid product + draws) x seeds must
// stay within kMaxSweepCases (a grid whose axes each fit can still multiply to 10^8).
void checkCaseCount(const std::string& file, const SweepInput& in, const GridValues& grid, std::size_t seeds) {
  const auto over = [](std::uint64_t a, std::uint64_t b) { return b != 0 && a > kMaxSweepCases / b; };
  std::uint64_t combos = grid.empty() ? 0 : 1;
  std::string shape;
  for (const auto& [key, values] : grid) {
    shape += fmt::format("{}{} {}", shape.empty() ? "" : " x ", values.size(), key);
    if (over(combos, values.size())) combos = kMaxSweepCases + 1;
    else combos *= values.size();
  }
  if (const auto* r = std::get_if<RandomSpec>(&in.spec.random)) combos += static_cast<std::uint64_t>(r->draws.value_or(0));
  combos = std::max<std::uint64_t>(combos, 1);
  std::uint64_t cases = combos;
  for (const std::uint64_t n : {static_cast<std::uint64_t>(in.bases.size()), static_cast<std::uint64_t>(std::max<std::size_t>(seeds, 1))}) {
    cases = over(cases, n) ? kMaxSweepCases + 1 : cases * n;
  }
  if (cases > kMaxSweepCases) {
    fail(file, "grid", fmt::format("{}{} base(s) x {} seed(s) is more than {} cases; split it into several sweep files", shape.empty() ? "" : shape + ", ", in.bases.size(), seeds, kMaxSweepCases));
  }
}

// Parameter combinations: the grid's product, then the random draws (or one empty
// combination for a seeds-only sweep).
std::vector<Json> parameterCombos(const std::string& file, const SweepInput& in, const GridValues& grid,
                                  const std::vector<RandomAxis>& random_axes) {
  std::vector<Json> combos = gridProduct(grid);
  if (const auto* r = std::get_if<RandomSpec>(&in.spec.random)) {
    core::RandomStream rng(static_cast<std::uint64_t>(r->seed), "sweep.random");
    for (std::int64_t d = 0; d < *r->draws; ++d) {
      Json p = Json::object();
      for (const auto& a : random_axes) p[a.key] = drawValue(a, rng);
      combos.push_back(p);
    }
  }
  if (combos.empty()) {
    if (std::holds_alternative<Grid>(in.spec.axes.grid)) {
      fail(file, "grid", "empty: the sweep would have no axes (leave \"grid\" out for a seeds-only sweep)");
    }
    combos.push_back(Json::object());
  }
  return combos;
}

std::string paramText(const Json& params, std::int64_t seed) {
  std::string s;
  for (const auto& [k, v] : params.items()) s += fmt::format("{}={} ", k, v.dump());
  return s + fmt::format("seed={}", seed);
}

std::string configSha(const scenario::Scenario& s) { return scenario::sha256Hex(s.resolved.dump(2) + "\n"); }

// The base scenario with its suite entry's overrides and the fixed ones.
scenario::Scenario loadBase(const std::string& file, const Base& base, const std::vector<std::string>& overrides) {
  try {
    return scenario::loadScenario(base.file, overrides);
  } catch (const core::ConfigError& e) {
    throw core::ConfigError(fmt::format("{}: base {} with \"set\": {}", file, base.file, e.what()));
  }
}

// The validated configuration of one parameter combination on a base.
std::string comboConfigSha(const std::string& file, const Base& base, const std::vector<std::string>& overrides,
                           const Json& params, const std::string& base_name, std::int64_t first_seed) {
  try {
    return configSha(scenario::loadScenario(base.file, overrides));
  } catch (const core::ConfigError& e) {
    throw core::ConfigError(fmt::format("{}: the case {} on {} is invalid: {}", file, paramText(params, first_seed),
                                        base_name, e.what()));
  }
}

// Every case of one base (each combination x each seed), validated before anything runs.
// `seen` maps the ids so far to what they run, to report two cases with the same parameters.
void addBaseCases(const std::string& file, const Base& base, const std::vector<std::string>& fixed,
                  const std::vector<Json>& combos, const std::optional<std::vector<std::int64_t>>& seeds, Sweep& sw,
                  std::map<std::string, std::string>& seen) {
  std::vector<std::string> base_overrides = base.overrides;
  base_overrides.insert(base_overrides.end(), fixed.begin(), fixed.end());
  const scenario::Scenario base_scenario = loadBase(file, base, base_overrides);
  sw.scenarios.push_back(base_scenario.name);
  const std::vector<std::int64_t> case_seeds = seeds ? *seeds : std::vector<std::int64_t>{base_scenario.seed};
  for (const auto& p : combos) {
    std::vector<std::string> overrides = base_overrides;
    for (const auto& [k, v] : p.items()) overrides.push_back(k + "=" + v.dump());
    const std::string config_sha = comboConfigSha(file, base, overrides, p, base_scenario.name, case_seeds.front());
    for (const auto seed : case_seeds) {
      SweepCase c{caseId(base_scenario.name, p, seed), base_scenario.name, p, seed, base.file, overrides, config_sha};
      const std::string what = fmt::format("{} on {}", paramText(p, seed), c.scenario);
      if (auto [it, fresh] = seen.emplace(c.id, what); !fresh) {
        fail(file, "cases", fmt::format("two cases have the same parameters ({}; and {}): make them differ", it->second, what));
      }
      sw.cases.push_back(std::move(c));
    }
  }
}

// The fixed overrides as recorded: the file's "set", then the command line's (parsed as JSON
// when they are JSON, as --set does).
Json setJson(const std::map<std::string, Json>& set, const std::vector<std::string>& extra_overrides) {
  Json out = core::JsonWriter::element(set);
  for (const auto& o : extra_overrides) {
    if (o.find('=') == std::string::npos) continue;
    auto [key, value] = core::parseAssignment(o);
    out[key] = std::move(value);
  }
  return out;
}

// What the sweep explores, as recorded in sweep.json: the axes (grid first, then random, each
// sorted by key), the fixed overrides, the random draws' seed and the seeds; and the sweep's
// identity, the hash of its expanded case list.
void recordExploration(const SweepInput& in, const GridValues& grid, const std::vector<RandomAxis>& random_axes,
                       const std::optional<std::vector<std::int64_t>>& seeds,
                       const std::vector<std::string>& extra_overrides, Sweep& sw) {
  sw.axes = Json::array();
  for (const auto& [k, values] : grid) sw.axes.push_back({{"key", k}, {"kind", "grid"}, {"values", values}});
  for (const auto& a : random_axes) sw.axes.push_back({{"key", a.key}, {"kind", "random"}, {"distribution", Json{{a.dist, a.args}}}});
  sw.set = setJson(in.spec.set, extra_overrides);
  const auto* r = std::get_if<RandomSpec>(&in.spec.random);
  sw.random = r == nullptr ? Json(nullptr) : Json{{"seed", r->seed}, {"draws", *r->draws}};
  sw.seeds = seeds ? Json(*seeds) : Json(nullptr);
  Json list = Json::array();
  for (const auto& c : sw.cases) list.push_back({{"id", c.id}, {"seed", c.seed}, {"config_sha256", c.config_sha256}});
  sw.sha256 = scenario::sha256Hex(Json{{"version", scenario::version()}, {"cases", list}}.dump());
}

}  // namespace

scenario::Scenario loadCaseScenario(const SweepCase& c) {
  scenario::Scenario s = scenario::loadScenario(c.base_file, c.overrides);
  if (configSha(s) != c.config_sha256) {
    throw core::ConfigError(fmt::format("{}: changed while the sweep was running (case {}); run the sweep again", c.base_file, c.id));
  }
  return s;
}

std::string caseId(const std::string& scenario_name, const Json& params, std::int64_t seed) {
  const Json canonical{{"params", params}, {"scenario", scenario_name}, {"seed", seed}};
  return "c" + scenario::sha256Hex(canonical.dump()).substr(0, 12);
}

std::string Shard::text() const { return fmt::format("{}/{}", index, count); }

Shard parseShard(const std::string& text) {
  const auto slash = text.find('/');
  auto parse = [&](const std::string& part) -> long long {
    if (part.empty() || part.size() > 6 || !std::all_of(part.begin(), part.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      throw core::ConfigError(fmt::format("--shard {}: expected K/N with integers 0 <= K < N, e.g. 0/4", text));
    }
    return std::stoll(part);
  };
  if (slash == std::string::npos) parse("");
  const long long k = parse(text.substr(0, slash));
  const long long n = parse(text.substr(slash + 1));
  if (n < 1 || k >= n) throw core::ConfigError(fmt::format("--shard {}: expected 0 <= K < N", text));
  return Shard{static_cast<int>(k), static_cast<int>(n)};
}

std::vector<SweepCase> shardCases(const std::vector<SweepCase>& sorted_cases, const std::optional<Shard>& shard) {
  if (!shard) return sorted_cases;
  std::vector<SweepCase> out;
  for (std::size_t i = 0; i < sorted_cases.size(); ++i) {
    if (static_cast<int>(i % static_cast<std::size_t>(shard->count)) == shard->index) out.push_back(sorted_cases[i]);
  }
  return out;
}

Sweep loadSweep(const std::string& file, const std::vector<std::string>& extra_overrides) {
  const Json j = core::loadJsonFile(file);
  // A suite file with a grid or seeds (a league) is a sweep over its own scenarios.
  const SweepInput in = j.is_object() && j.contains("scenarios") ? readLeague(file) : readSweepFile(file, j);
  Sweep sw;
  sw.file = file;
  sw.name = in.name;
  sw.description = in.spec.description;
  sw.base = in.base;
  sw.base_kind = in.base_kind;
  const GridValues grid = gridValues(in.spec.axes);
  const std::vector<RandomAxis> random_axes = randomAxes(in.spec);
  const auto seeds = seedList(in.spec.axes.seeds);
  checkCaseCount(file, in, grid, seeds ? seeds->size() : 1);
  const std::vector<Json> combos = parameterCombos(file, in, grid, random_axes);
  std::vector<std::string> fixed;
  for (const auto& [k, v] : in.spec.set) fixed.push_back(k + "=" + v.dump());
  fixed.insert(fixed.end(), extra_overrides.begin(), extra_overrides.end());
  std::map<std::string, std::string> seen;  // id -> description, to report collisions
  for (const auto& base : in.bases) addBaseCases(file, base, fixed, combos, seeds, sw, seen);
  std::sort(sw.cases.begin(), sw.cases.end(), [](const SweepCase& a, const SweepCase& b) { return a.id < b.id; });
  recordExploration(in, grid, random_axes, seeds, extra_overrides, sw);
  return sw;
}

std::vector<core::ParamDoc> describeSweepKeys() { return core::describeParams<SweepFile>(); }

void GridRange::validate(const core::ParamCheck& check) const {
  if (!from || !to || !steps) {
    check.fail(fmt::format("{} is required (a range needs from, to and steps)", !from ? "from" : !to ? "to" : "steps"));
  }
}

void SeedRange::validate(const core::ParamCheck& check) const {
  if (!from || !to) check.fail(fmt::format("{} is required (a seed range needs from and to)", !from ? "from" : "to"));
  if (*to < *from || *to - *from > 99999) check.fail(fmt::format("to = {} is out of range [{}, {}]", *to, *from, *from + 99999));
}

std::pair<std::string, const std::vector<Json>*> Distribution::given() const {
  if (!uniform.empty()) return {"uniform", &uniform};
  if (!log_uniform.empty()) return {"log_uniform", &log_uniform};
  if (!normal.empty()) return {"normal", &normal};
  return {"choice", &choice};
}

void Distribution::validate(const core::ParamCheck& check) const {
  if (uniform.empty() + log_uniform.empty() + normal.empty() + choice.empty() != 3) {
    check.fail("uniform, log_uniform, normal or choice: give exactly one distribution");
  }
  const auto [dist, args] = given();
  if (dist == "choice") return;
  const bool numbers = args->size() == 2 && std::all_of(args->begin(), args->end(), [](const Json& v) {
    return v.is_number() && std::isfinite(v.get<double>());
  });
  if (!numbers) check.fail(dist + " must be two finite numbers");
  if (dist == "normal" && (*args)[1].get<double>() < 0) check.fail("normal: the standard deviation must be >= 0");
  if (dist != "normal" && (*args)[0].get<double>() > (*args)[1].get<double>()) check.fail(dist + ": expected lo <= hi");
  if (dist == "log_uniform" && (*args)[0].get<double>() <= 0) check.fail("log_uniform needs 0 < lo");
}

void RandomSpec::validate(const core::ParamCheck& check) const {
  if (!draws) check.fail("draws is required (how many random cases)");
  if (axes.empty()) check.fail("axes must not be empty: {\"key\": {\"uniform\": [lo, hi]}, ...}");
  checkKeys(axes, "axes", check);
}

void SweepAxes::validate(const core::ParamCheck& check) const {
  if (const auto* g = std::get_if<Grid>(&grid)) {
    checkKeys(*g, "grid", check);
    for (const auto& [k, axis] : *g) checkAxisValues(k, axisValues(axis), check);
  }
  checkSeeds(seeds, check);
}

void SweepFile::validate(const core::ParamCheck& check) const {
  if (const std::string why = name ? core::folderNameProblem(*name) : ""; !why.empty()) {
    check.fail(fmt::format("name = \"{}\": {}", *name, why));
  }
  if (base.empty() == suite.empty()) check.fail("base: give exactly one of \"base\" (a scenario file) or \"suite\"");
  checkKeys(set, "set", check);
  axes.validate(check);  // visited inline, so checked here
  if (const auto* g = std::get_if<Grid>(&axes.grid)) notInSet(*g, set, "grid", check);
  if (const auto* r = std::get_if<RandomSpec>(&random)) notInSet(r->axes, set, "random.axes", check);
}

}  // namespace carbench::batch
