#include "batch/sweep.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <fmt/format.h>

#include "core/error.h"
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

bool validName(const std::string& s) {
  if (s.empty()) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
  });
}

double number(const std::string& file, const std::string& key, const Json& v) {
  if (!v.is_number()) fail(file, key, fmt::format("expected a number, got {}", v.dump()));
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(file, key, "expected a finite number");
  return d;
}

std::int64_t integer(const std::string& file, const std::string& key, const Json& v, std::int64_t lo, std::int64_t hi) {
  if (!v.is_number_integer()) fail(file, key, fmt::format("expected an integer, got {}", v.dump()));
  const auto i = v.get<std::int64_t>();
  if (i < lo || i > hi) fail(file, key, fmt::format("{} is outside [{}, {}]", i, lo, hi));
  return i;
}

void checkAxisKey(const std::string& file, const std::string& section, const std::string& key) {
  if (key.empty() || key.find('=') != std::string::npos || key.front() == '.' || key.back() == '.' ||
      key.find("..") != std::string::npos) {
    fail(file, section, fmt::format("\"{}\" is not a scenario key like car.motor.tau_s", key));
  }
}

// One grid axis: a non-empty list of distinct values, or {"from", "to", "steps"}.
std::vector<Json> gridValues(const std::string& file, const std::string& key, const Json& spec) {
  const std::string where = "grid." + key;
  std::vector<Json> values;
  if (spec.is_array()) {
    for (const auto& v : spec) values.push_back(v);
  } else if (spec.is_object()) {
    for (const auto& [k, v] : spec.items()) {
      if (k != "from" && k != "to" && k != "steps") fail(file, where + "." + k, "unknown key (a range has from, to, steps)");
    }
    if (!spec.contains("from") || !spec.contains("to") || !spec.contains("steps")) {
      fail(file, where, "a range needs \"from\", \"to\" and \"steps\"");
    }
    const double from = number(file, where + ".from", spec["from"]);
    const double to = number(file, where + ".to", spec["to"]);
    const auto steps = integer(file, where + ".steps", spec["steps"], 0, 100000);
    for (std::int64_t i = 0; i < steps; ++i) {
      const double v = steps == 1 ? from : from + (to - from) * static_cast<double>(i) / static_cast<double>(steps - 1);
      values.emplace_back(round12(v));
    }
  } else {
    fail(file, where, "expected a list of values or {\"from\", \"to\", \"steps\"}");
  }
  if (values.empty()) fail(file, where, "no values: the grid's product would be empty");
  for (std::size_t i = 0; i < values.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (values[i] == values[j]) fail(file, where, fmt::format("value {} is listed twice", values[i].dump()));
    }
  }
  return values;
}

struct RandomAxis {
  std::string key;
  std::string dist;  // uniform | log_uniform | normal | choice
  Json args;
};

RandomAxis randomAxis(const std::string& file, const std::string& key, const Json& spec) {
  const std::string where = "random.axes." + key;
  if (!spec.is_object() || spec.size() != 1) {
    fail(file, where, "expected one of {\"uniform\": [lo, hi]}, {\"log_uniform\": [lo, hi]}, {\"normal\": [mean, std]}, {\"choice\": [values]}");
  }
  RandomAxis a{key, spec.begin().key(), spec.begin().value()};
  const std::string at = where + "." + a.dist;
  if (a.dist == "choice") {
    if (!a.args.is_array() || a.args.empty()) fail(file, at, "expected a non-empty list of values");
    return a;
  }
  if (a.dist != "uniform" && a.dist != "log_uniform" && a.dist != "normal") {
    fail(file, at, "unknown distribution (uniform, log_uniform, normal, choice)");
  }
  if (!a.args.is_array() || a.args.size() != 2) fail(file, at, "expected two numbers");
  const double p0 = number(file, at + "[0]", a.args[0]);
  const double p1 = number(file, at + "[1]", a.args[1]);
  if (a.dist == "normal" && p1 < 0) fail(file, at, "the standard deviation must be >= 0");
  if (a.dist != "normal" && p0 > p1) fail(file, at, "expected lo <= hi");
  if (a.dist == "log_uniform" && p0 <= 0) fail(file, at, "log_uniform needs 0 < lo");
  return a;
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

std::vector<std::int64_t> parseSeeds(const std::string& file, const Json& spec) {
  std::vector<std::int64_t> seeds;
  if (spec.is_array()) {
    for (std::size_t i = 0; i < spec.size(); ++i) {
      seeds.push_back(integer(file, fmt::format("seeds[{}]", i), spec[i], 0, INT64_MAX));
    }
  } else if (spec.is_object()) {
    for (const auto& [k, v] : spec.items()) {
      if (k != "from" && k != "to") fail(file, "seeds." + k, "unknown key (seeds are a list or {\"from\", \"to\"})");
    }
    if (!spec.contains("from") || !spec.contains("to")) fail(file, "seeds", "a seed range needs \"from\" and \"to\"");
    const auto from = integer(file, "seeds.from", spec["from"], 0, INT64_MAX);
    const auto to = integer(file, "seeds.to", spec["to"], from, from + 99999);
    for (auto s = from; s <= to; ++s) seeds.push_back(s);
  } else {
    fail(file, "seeds", "expected a list of integers or {\"from\", \"to\"}");
  }
  if (seeds.empty()) fail(file, "seeds", "no seeds: the sweep would be empty");
  std::set<std::int64_t> seen;
  for (auto s : seeds) {
    if (!seen.insert(s).second) fail(file, "seeds", fmt::format("seed {} is listed twice", s));
  }
  return seeds;
}

std::string paramText(const Json& params, std::int64_t seed) {
  std::string s;
  for (const auto& [k, v] : params.items()) s += fmt::format("{}={} ", k, v.dump());
  return s + fmt::format("seed={}", seed);
}

std::string configSha(const scenario::Scenario& s) { return scenario::sha256Hex(s.resolved.dump(2) + "\n"); }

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
  if (!j.is_object()) throw core::ConfigError(fmt::format("{}: a sweep must be a JSON object", file));
  // A suite file with a grid or seeds (a league) is a sweep over its own scenarios.
  const bool league = j.contains("scenarios");
  static const std::set<std::string> kKeys{"name", "description", "base", "suite", "set", "grid", "random", "seeds"};
  static const std::set<std::string> kLeagueKeys{"name", "description", "scenarios", "grid", "seeds"};
  for (const auto& [k, v] : j.items()) {
    if (league && !kLeagueKeys.count(k)) fail(file, k, "unknown key (a suite swept as a league has name, description, scenarios, grid, seeds)");
    if (!league && !kKeys.count(k)) {
      fail(file, k, "unknown key (a sweep has name, description, base or suite, set, grid, random, seeds)");
    }
  }
  Sweep sw;
  sw.file = file;
  sw.name = fs::path(file).stem().string();
  if (j.contains("name")) {
    if (!j["name"].is_string() || !validName(j["name"].get<std::string>())) {
      fail(file, "name", "expected a name of letters, digits, '_', '-', '.' (it names the output folder)");
    }
    sw.name = j["name"].get<std::string>();
  }
  if (j.contains("description")) {
    if (!j["description"].is_string()) fail(file, "description", "expected a string");
    sw.description = j["description"].get<std::string>();
  }

  // Bases: one scenario, or every entry of a suite (with the suite's own overrides).
  struct Base {
    std::string file;
    std::vector<std::string> overrides;
  };
  std::vector<Base> bases;
  const fs::path dir = fs::path(file).parent_path();
  if (league) {
    sw.base = fs::path(file).filename().string();
    sw.base_kind = "suite";
    for (const auto& e : scenario::loadSuite(file).entries) bases.push_back({e.file, e.overrides});
  } else {
    if (j.contains("base") == j.contains("suite")) fail(file, "base", "give exactly one of \"base\" (a scenario file) or \"suite\"");
    const std::string base_key = j.contains("base") ? "base" : "suite";
    if (!j[base_key].is_string()) fail(file, base_key, "expected a file name relative to the sweep file");
    sw.base = j[base_key].get<std::string>();
    sw.base_kind = base_key == "base" ? "scenario" : "suite";
    const std::string base_path = (dir / sw.base).lexically_normal().string();
    if (!fs::is_regular_file(base_path)) fail(file, base_key, fmt::format("{} does not exist", base_path));
    if (base_key == "base") {
      if (scenario::isSuiteFile(base_path)) fail(file, "base", fmt::format("{} is a suite: write \"suite\": ...", base_path));
      bases.push_back({base_path, {}});
    } else {
      if (!scenario::isSuiteFile(base_path)) fail(file, "suite", fmt::format("{} is not a suite (no \"scenarios\")", base_path));
      for (const auto& e : scenario::loadSuite(base_path).entries) bases.push_back({e.file, e.overrides});
    }
  }

  // Fixed overrides.
  std::vector<std::string> fixed;
  Json set = Json::object();
  if (j.contains("set")) {
    if (!j["set"].is_object()) fail(file, "set", "expected an object {\"key\": value}");
    set = j["set"];
    for (const auto& [k, v] : set.items()) {
      checkAxisKey(file, "set", k);
      fixed.push_back(k + "=" + v.dump());
    }
  }
  fixed.insert(fixed.end(), extra_overrides.begin(), extra_overrides.end());

  // Grid axes (sorted by key: nlohmann objects are ordered maps).
  std::vector<std::pair<std::string, std::vector<Json>>> grid;
  bool has_grid = false;
  if (j.contains("grid")) {
    if (!j["grid"].is_object()) fail(file, "grid", "expected an object {\"key\": [values] or {\"from\", \"to\", \"steps\"}}");
    for (const auto& [k, v] : j["grid"].items()) {
      checkAxisKey(file, "grid", k);
      if (set.contains(k)) fail(file, "grid." + k, "is also in \"set\"");
      grid.emplace_back(k, gridValues(file, k, v));
    }
    has_grid = !grid.empty();
  }

  // Random axes.
  std::vector<RandomAxis> random_axes;
  std::int64_t random_seed = 1;
  std::int64_t draws = 0;
  if (j.contains("random")) {
    const Json& r = j["random"];
    if (!r.is_object()) fail(file, "random", "expected {\"seed\", \"draws\", \"axes\"}");
    for (const auto& [k, v] : r.items()) {
      if (k != "seed" && k != "draws" && k != "axes") fail(file, "random." + k, "unknown key (random has seed, draws, axes)");
    }
    if (!r.contains("draws")) fail(file, "random.draws", "missing (how many random cases)");
    draws = integer(file, "random.draws", r["draws"], 0, 1000000);
    if (draws == 0) fail(file, "random.draws", "0 draws: the random part would be empty");
    if (r.contains("seed")) random_seed = integer(file, "random.seed", r["seed"], 0, INT64_MAX);
    if (!r.contains("axes") || !r["axes"].is_object() || r["axes"].empty()) {
      fail(file, "random.axes", "expected a non-empty object {\"key\": {\"uniform\": [lo, hi]}, ...}");
    }
    for (const auto& [k, v] : r["axes"].items()) {
      checkAxisKey(file, "random.axes", k);
      if (set.contains(k)) fail(file, "random.axes." + k, "is also in \"set\"");
      random_axes.push_back(randomAxis(file, k, v));
    }
  }

  std::optional<std::vector<std::int64_t>> seeds;
  if (j.contains("seeds")) seeds = parseSeeds(file, j["seeds"]);

  // Parameter combinations: the grid's product, then the random draws.
  std::vector<Json> combos;
  if (has_grid) {
    std::vector<std::size_t> index(grid.size(), 0);
    bool done = false;
    while (!done) {
      Json p = Json::object();
      for (std::size_t a = 0; a < grid.size(); ++a) p[grid[a].first] = grid[a].second[index[a]];
      combos.push_back(p);
      // Odometer: the last axis varies fastest.
      std::size_t a = grid.size();
      while (true) {
        if (a == 0) {
          done = true;
          break;
        }
        --a;
        if (++index[a] < grid[a].second.size()) break;
        index[a] = 0;
      }
    }
  }
  if (!random_axes.empty()) {
    core::RandomStream rng(static_cast<std::uint64_t>(random_seed), "sweep.random");
    for (std::int64_t d = 0; d < draws; ++d) {
      Json p = Json::object();
      for (const auto& a : random_axes) p[a.key] = drawValue(a, rng);
      combos.push_back(p);
    }
  }
  if (!has_grid && random_axes.empty()) {
    if (j.contains("grid")) fail(file, "grid", "empty: the sweep would have no axes (leave \"grid\" out for a seeds-only sweep)");
    combos.push_back(Json::object());  // a seeds-only sweep
  }

  // Cases, each validated before anything runs.
  std::map<std::string, std::string> seen;  // id -> description, to report collisions
  for (const auto& base : bases) {
    std::vector<std::string> base_overrides = base.overrides;
    base_overrides.insert(base_overrides.end(), fixed.begin(), fixed.end());
    scenario::Scenario base_scenario;
    try {
      base_scenario = scenario::loadScenario(base.file, base_overrides);
    } catch (const core::ConfigError& e) {
      throw core::ConfigError(fmt::format("{}: base {} with \"set\": {}", file, base.file, e.what()));
    }
    sw.scenarios.push_back(base_scenario.name);
    const std::vector<std::int64_t> case_seeds = seeds ? *seeds : std::vector<std::int64_t>{base_scenario.seed};
    for (const auto& p : combos) {
      std::vector<std::string> overrides = base_overrides;
      for (const auto& [k, v] : p.items()) overrides.push_back(k + "=" + v.dump());
      std::string config_sha;
      try {
        config_sha = configSha(scenario::loadScenario(base.file, overrides));
      } catch (const core::ConfigError& e) {
        throw core::ConfigError(fmt::format("{}: the case {} on {} is invalid: {}", file, paramText(p, case_seeds.front()),
                                            base_scenario.name, e.what()));
      }
      for (const auto seed : case_seeds) {
        SweepCase c;
        c.scenario = base_scenario.name;
        c.params = p;
        c.seed = seed;
        c.id = caseId(c.scenario, c.params, c.seed);
        c.base_file = base.file;
        c.overrides = overrides;
        c.config_sha256 = config_sha;
        const std::string what = fmt::format("{} on {}", paramText(p, seed), c.scenario);
        if (auto [it, fresh] = seen.emplace(c.id, what); !fresh) {
          fail(file, "cases", fmt::format("two cases have the same parameters ({}; and {}): make them differ", it->second, what));
        }
        sw.cases.push_back(std::move(c));
      }
    }
  }
  std::sort(sw.cases.begin(), sw.cases.end(), [](const SweepCase& a, const SweepCase& b) { return a.id < b.id; });

  // What the sweep explores, as recorded in sweep.json: the axes (grid first, then random,
  // each sorted by key), the fixed overrides, the random draws' seed and the seeds.
  sw.axes = Json::array();
  for (const auto& [k, values] : grid) sw.axes.push_back({{"key", k}, {"kind", "grid"}, {"values", values}});
  for (const auto& a : random_axes) sw.axes.push_back({{"key", a.key}, {"kind", "random"}, {"distribution", Json{{a.dist, a.args}}}});
  Json set_json = set;
  for (const auto& o : extra_overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos) continue;
    Json value;
    try {
      value = Json::parse(o.substr(eq + 1));
    } catch (const Json::parse_error&) {
      value = o.substr(eq + 1);
    }
    set_json[o.substr(0, eq)] = value;
  }
  sw.set = set_json;
  sw.random = random_axes.empty() ? Json(nullptr) : Json{{"seed", random_seed}, {"draws", draws}};
  sw.seeds = seeds ? Json(*seeds) : Json(nullptr);

  Json list = Json::array();
  for (const auto& c : sw.cases) list.push_back({{"id", c.id}, {"seed", c.seed}, {"config_sha256", c.config_sha256}});
  sw.sha256 = scenario::sha256Hex(Json{{"version", scenario::version()}, {"cases", list}}.dump());
  return sw;
}

}  // namespace carbench::batch
