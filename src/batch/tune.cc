#include "batch/tune.h"

#include <nlopt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <limits>
#include <utility>

#include <fmt/format.h>

#include "batch/worker_pool.h"
#include "core/assignment.h"
#include "core/error.h"
#include "core/files.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"

namespace carbench::batch {

namespace fs = std::filesystem;
using core::Json;

const std::vector<std::string>& tuneAlgorithms() {
  static const std::vector<std::string> a = {"neldermead", "sbplx", "bobyqa", "cobyla"};
  return a;
}

namespace {

nlopt_algorithm algorithmOf(const std::string& name) {
  if (name == "neldermead") return NLOPT_LN_NELDERMEAD;
  if (name == "sbplx") return NLOPT_LN_SBPLX;
  if (name == "bobyqa") return NLOPT_LN_BOBYQA;
  if (name == "cobyla") return NLOPT_LN_COBYLA;
  throw core::ConfigError(fmt::format("--algorithm {}: expected one of {}", name, fmt::join(tuneAlgorithms(), ", ")));
}

struct Search {
  const std::vector<double>* lo;
  const std::vector<double>* hi;
  const std::function<double(const std::vector<double>&)>* fn;
  std::vector<double> x;  // scratch, in parameter units
  std::vector<double> best_x;
  double best_f = std::numeric_limits<double>::infinity();
  int evaluations = 0;
  int budget = 0;
  // Every point evaluated (in the unit box, as NLopt asks for it) and its value: an algorithm that
  // asks for a point again (Nelder-Mead and Subplex ask for the start again) gets the value back
  // without spending an evaluation. Repeats are bounded so a search that only repeats ends.
  std::vector<std::pair<std::vector<double>, double>> seen;
  int repeats = 0;
  std::exception_ptr error;
  nlopt_opt opt = nullptr;
};

const double* known(const Search& s, const std::vector<double>& t) {
  for (const auto& [u, f] : s.seen) {
    if (u == t) return &f;
  }
  return nullptr;
}

// fn at s->x (the unit-box point t), once per distinct point; false when fn threw.
bool evaluate(Search* s, const std::vector<double>& t, double* f) {
  try {
    *f = (*s->fn)(s->x);
  } catch (...) {
    s->error = std::current_exception();
    return false;
  }
  ++s->evaluations;
  if (!std::isfinite(*f)) *f = std::numeric_limits<double>::max();
  s->seen.emplace_back(t, *f);
  if (*f < s->best_f) {
    s->best_f = *f;
    s->best_x = s->x;
  }
  return true;
}

// NLopt works in the unit box; the objective sees parameter units. Exceptions must not cross C.
double objectiveThunk(unsigned n, const double* t, double* grad, void* data) {
  (void)grad;  // derivative-free algorithms only
  auto* s = static_cast<Search*>(data);
  std::vector<double> tc(n);
  for (unsigned i = 0; i < n; ++i) tc[i] = std::clamp(t[i], 0.0, 1.0);
  if (const double* f = known(*s, tc); f != nullptr && !s->error && s->repeats++ <= 10 * s->budget) return *f;
  if (s->error || s->evaluations >= s->budget || s->repeats > 10 * s->budget) {
    nlopt_force_stop(s->opt);
    return s->best_f;
  }
  for (unsigned i = 0; i < n; ++i) s->x[i] = (*s->lo)[i] + tc[i] * ((*s->hi)[i] - (*s->lo)[i]);
  double f = 0.0;
  if (!evaluate(s, tc, &f)) {
    nlopt_force_stop(s->opt);
    return 0.0;
  }
  return f;
}

std::string stopText(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS: return "success";
    case NLOPT_STOPVAL_REACHED: return "stopval reached";
    case NLOPT_FTOL_REACHED: return "ftol reached";
    case NLOPT_XTOL_REACHED: return "xtol reached (converged)";
    case NLOPT_MAXEVAL_REACHED: return "budget used";
    case NLOPT_MAXTIME_REACHED: return "time limit";
    case NLOPT_FORCED_STOP: return "budget used";
    case NLOPT_ROUNDOFF_LIMITED: return "roundoff limited";
    default: return fmt::format("nlopt result {}", static_cast<int>(r));
  }
}

}  // namespace

MinimizeResult minimizeBounded(const std::vector<double>& lo, const std::vector<double>& hi, const std::vector<double>& x0,
                               const std::function<double(const std::vector<double>&)>& fn, const MinimizeOptions& options) {
  const unsigned n = static_cast<unsigned>(lo.size());
  if (n == 0 || hi.size() != n || x0.size() != n) throw core::ConfigError("tune: bounds and start must have the same, non-zero size");
  for (unsigned i = 0; i < n; ++i) {
    if (!(hi[i] > lo[i])) throw core::ConfigError(fmt::format("tune: parameter {} has an empty range [{}, {}]", i, lo[i], hi[i]));
  }
  if (options.budget < 1) throw core::ConfigError("--budget must be at least 1");
  nlopt_algorithm algo = algorithmOf(options.algorithm);
  // BOBYQA needs at least two dimensions' worth of interpolation points; one parameter uses Subplex.
  if (n == 1 && algo == NLOPT_LN_BOBYQA) algo = NLOPT_LN_SBPLX;
  Search s;
  s.lo = &lo;
  s.hi = &hi;
  s.fn = &fn;
  s.x.assign(n, 0.0);
  s.budget = options.budget;
  nlopt_srand(1);  // the local algorithms are deterministic; this pins any randomised fallback
  s.opt = nlopt_create(algo, n);
  if (s.opt == nullptr) throw core::ConfigError("tune: NLopt could not create the optimiser");
  std::vector<double> zeros(n, 0.0), ones(n, 1.0), t(n), step(n, std::clamp(options.initial_step, 1e-6, 1.0));
  for (unsigned i = 0; i < n; ++i) t[i] = std::clamp((x0[i] - lo[i]) / (hi[i] - lo[i]), 0.0, 1.0);
  nlopt_set_lower_bounds(s.opt, zeros.data());
  nlopt_set_upper_bounds(s.opt, ones.data());
  nlopt_set_initial_step(s.opt, step.data());
  nlopt_set_min_objective(s.opt, objectiveThunk, &s);
  // The budget counts distinct points (Search::seen); NLopt's own count includes repeats.
  nlopt_set_maxeval(s.opt, 11 * options.budget + 1);
  nlopt_set_xtol_rel(s.opt, options.xtol_rel);
  double f = 0.0;
  // The start point is always the first evaluation, whatever the algorithm asks for first.
  for (unsigned i = 0; i < n; ++i) s.x[i] = std::clamp(x0[i], lo[i], hi[i]);
  nlopt_result r = evaluate(&s, t, &f) ? NLOPT_SUCCESS : NLOPT_FORCED_STOP;
  if (r == NLOPT_SUCCESS) r = nlopt_optimize(s.opt, t.data(), &f);
  nlopt_destroy(s.opt);
  if (s.error) std::rethrow_exception(s.error);
  MinimizeResult out;
  out.x = s.best_x.empty() ? x0 : s.best_x;
  out.f = s.best_f;
  out.evaluations = s.evaluations;
  out.stop_reason = s.evaluations >= s.budget ? "budget used" : stopText(r);
  return out;
}

namespace {

struct CaseSpec {
  std::string file;
  std::vector<std::string> overrides;  // the suite entry's, then the command line's
  std::string name;
  std::int64_t seed = 0;
};

// Every (scenario, seed) case of one candidate.
std::vector<CaseSpec> caseSpecs(const TuneOptions& o) {
  std::vector<CaseSpec> out;
  for (const auto& file : o.scenarios) {
    std::vector<std::pair<std::string, std::vector<std::string>>> entries;
    if (scenario::isSuiteFile(file)) {
      const auto suite = scenario::loadSuite(file);
      if (suite.isLeague()) throw core::ConfigError(fmt::format("{}: a league (grid/seeds) cannot be tuned; name its scenarios", file));
      for (const auto& e : suite.entries) entries.emplace_back(e.file, e.overrides);
    } else {
      entries.emplace_back(file, std::vector<std::string>{});
    }
    for (auto& [f, ov] : entries) {
      ov.insert(ov.end(), o.sets.begin(), o.sets.end());
      const scenario::Scenario sc = scenario::loadScenario(f, ov);
      const std::vector<std::int64_t> seeds = o.seeds.empty() ? std::vector<std::int64_t>{sc.seed} : o.seeds;
      for (const auto seed : seeds) out.push_back({f, ov, sc.name, seed});
    }
  }
  if (out.empty()) throw core::ConfigError("tune: no scenario given");
  return out;
}

const Json* findPath(const Json& root, const std::string& key) {
  const Json* node = &root;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!node->is_object() || !node->contains(part)) return nullptr;
    node = &(*node)[part];
    if (dot == std::string::npos) return node;
    start = dot + 1;
  }
}

double parseNumber(const std::string& text, const std::string& what) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(v)) throw std::invalid_argument(text);
    return v;
  } catch (const std::exception&) {
    throw core::ConfigError(fmt::format("--params {}: '{}' is not a number", what, text));
  }
}

std::string overrideOf(const std::string& key, double value) { return fmt::format("{}={:.17g}", key, value); }

}  // namespace

std::vector<TuneParam> resolveTuneParams(const TuneOptions& o) {
  if (o.params.empty()) throw core::ConfigError("--params: name at least one parameter, e.g. --params controller.lookahead_gain");
  const auto cases = caseSpecs(o);
  const scenario::Scenario sc = scenario::loadScenario(cases.front().file, cases.front().overrides);
  const auto rows = scenario::describeScenarioKeys();
  std::vector<TuneParam> out;
  for (const auto& spec : o.params) {
    TuneParam p;
    const auto eq = spec.find('=');
    p.key = spec.substr(0, eq);
    if (p.key.empty()) throw core::ConfigError(fmt::format("--params {}: empty key", spec));
    for (const auto& q : out) {
      if (q.key == p.key) throw core::ConfigError(fmt::format("--params {}: named twice", p.key));
    }
    // The documented row: the key itself, or for a component the row of its type.
    const core::ParamDoc* row = nullptr;
    for (const auto& r : rows) {
      if (r.key == p.key) row = &r;
    }
    for (const char* component : {"controller", "estimator"}) {
      const std::string prefix = std::string(component) + ".";
      if (row == nullptr && p.key.rfind(prefix, 0) == 0 && sc.resolved.contains(component)) {
        const std::string type = sc.resolved[component].value("type", std::string());
        const std::string typed = prefix + type + "." + p.key.substr(prefix.size());
        for (const auto& r : rows) {
          if (r.key == typed) row = &r;
        }
      }
    }
    if (row == nullptr) throw core::ConfigError(fmt::format("--params {}: not a parameter of {} (see `carbench params`)", p.key, sc.source));
    if (row->type != "number") throw core::ConfigError(fmt::format("--params {}: is a {}; only numbers can be tuned", p.key, row->type));
    p.unit = row->unit;
    if (eq != std::string::npos) {
      const std::string range = spec.substr(eq + 1);
      const auto colon = range.find(':');
      if (colon == std::string::npos) throw core::ConfigError(fmt::format("--params {}: expected KEY=LO:HI", spec));
      p.lo = parseNumber(range.substr(0, colon), spec);
      p.hi = parseNumber(range.substr(colon + 1), spec);
      p.bounds_from = "given";
    } else {
      // "[lo, hi]" as the parameter table prints it.
      const std::string& r = row->range;
      const auto comma = r.find(',');
      if (r.size() < 5 || r.front() != '[' || r.back() != ']' || comma == std::string::npos) {
        throw core::ConfigError(fmt::format("--params {}: no documented range; give one as {}=LO:HI", p.key, p.key));
      }
      p.lo = parseNumber(r.substr(1, comma - 1), p.key);
      p.hi = parseNumber(r.substr(comma + 2, r.size() - comma - 3), p.key);
      if (std::abs(p.lo) > 1e12 || std::abs(p.hi) > 1e12) {
        throw core::ConfigError(fmt::format("--params {}: the documented range {} is unbounded; give one as {}=LO:HI", p.key, r, p.key));
      }
      p.bounds_from = "documented";
    }
    if (!(p.hi > p.lo)) throw core::ConfigError(fmt::format("--params {}: empty range [{}, {}]", p.key, p.lo, p.hi));
    // The scenario's own value (the resolved configuration flattens a component's keys).
    const Json* v = findPath(sc.resolved, p.key);
    p.start = v != nullptr && v->is_number() ? v->get<double>() : 0.5 * (p.lo + p.hi);
    p.start = std::clamp(p.start, p.lo, p.hi);
    // Both ends must make a valid scenario (a given range may exceed the documented one).
    for (const double x : {p.lo, p.hi}) {
      auto ov = cases.front().overrides;
      ov.push_back(overrideOf(p.key, x));
      scenario::loadScenario(cases.front().file, ov);
    }
    out.push_back(p);
  }
  return out;
}

Json TuneReport::json() const {
  Json j;
  j["kind"] = "tune";
  Json ps = Json::array();
  for (const auto& p : params) {
    ps.push_back({{"key", p.key}, {"lo", p.lo}, {"hi", p.hi}, {"start", p.start}, {"unit", p.unit}, {"bounds_from", p.bounds_from}});
  }
  j["params"] = ps;
  j["cases"] = case_names;
  Json ev = Json::array();
  for (const auto& e : evaluations) {
    ev.push_back({{"index", e.index}, {"params", e.params}, {"objective", e.objective}, {"lateral_rms_m", e.lateral_rms_m},
                  {"cmd_jitter_std_rad_s", e.cmd_jitter_std_rad_s}, {"failed_criteria", e.failed_criteria},
                  {"failed_runs", e.failed_runs}});
  }
  j["evaluations"] = ev;
  j["best"] = evaluations.empty() ? Json(nullptr) : ev[best];
  j["start"] = evaluations.empty() ? Json(nullptr) : ev[0];
  j["stop_reason"] = stop_reason;
  j["jobs"] = jobs;
  j["wall_s"] = wall_s;
  return j;
}

namespace {

// --out must be a new folder or one without a tuning in it.
void checkTuneOut(const std::string& out) {
  if (out.empty()) return;
  if (core::pathExists(out) && !core::isFolder(out)) throw core::ConfigError(fmt::format("--out {}: is a file", out));
  if (core::isFolder(out) && core::pathExists(fs::path(out) / "tune.json")) {
    throw core::ConfigError(fmt::format("--out {}: holds a tuning already (tune.json); choose another folder", out));
  }
}

// Every case with the parameters at `x`.
std::vector<scenario::RunResult> runCases(const std::vector<CaseSpec>& cases, const std::vector<TuneParam>& params,
                                          const std::vector<double>& x, int jobs) {
  std::vector<scenario::RunResult> results(cases.size());
  parallelFor(cases.size(), jobs, [&](std::size_t i) {
    auto ov = cases[i].overrides;
    for (std::size_t k = 0; k < x.size(); ++k) ov.push_back(overrideOf(params[k].key, x[k]));
    const scenario::Scenario sc = scenario::loadScenario(cases[i].file, ov);
    results[i] = scenario::runScenario(sc, cases[i].seed);
    results[i].trajectory.clear();  // keep memory flat over long searches
  });
  return results;
}

// The objective of one point from its runs, reduced in case order: the same for any number
// of workers.
TuneEvaluation evaluation(const std::vector<scenario::RunResult>& results, const std::vector<TuneParam>& params,
                          const std::vector<double>& x, const TuneOptions& o) {
  TuneEvaluation e;
  for (std::size_t k = 0; k < x.size(); ++k) e.params[params[k].key] = x[k];
  double lat = 0.0, jit = 0.0;
  for (const auto& r : results) {
    if (!r.ok()) {
      ++e.failed_runs;
      lat += o.failure_penalty;
      jit += o.failure_penalty;
      continue;
    }
    for (const auto& c : r.criteria) e.failed_criteria += c.pass ? 0 : 1;
    auto get = [&](const char* m) {
      auto it = r.metrics.find(m);
      return it == r.metrics.end() ? o.failure_penalty : it->second;
    };
    lat += get("lateral_rms_m");
    jit += get("cmd_jitter_std_rad_s");
  }
  const double n = static_cast<double>(results.size());
  e.lateral_rms_m = lat / n;
  e.cmd_jitter_std_rad_s = jit / n;
  e.objective = e.lateral_rms_m + o.jitter_weight * e.cmd_jitter_std_rad_s +
                o.failure_penalty * static_cast<double>(e.failed_criteria + e.failed_runs) / n;
  return e;
}

std::size_t bestEvaluation(const std::vector<TuneEvaluation>& evaluations) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < evaluations.size(); ++i) {
    if (evaluations[i].objective < evaluations[best].objective) best = i;
  }
  return best;
}

std::string evaluationsCsv(const TuneReport& rep) {
  std::string csv = "index";
  for (const auto& p : rep.params) csv += "," + p.key;
  csv += ",objective,lateral_rms_m,cmd_jitter_std_rad_s,failed_criteria,failed_runs\n";
  for (const auto& e : rep.evaluations) {
    csv += std::to_string(e.index);
    for (const auto& p : rep.params) csv += fmt::format(",{:.9g}", e.params[p.key].get<double>());
    csv += fmt::format(",{:.9g},{:.9g},{:.9g},{},{}\n", e.objective, e.lateral_rms_m, e.cmd_jitter_std_rad_s, e.failed_criteria,
                       e.failed_runs);
  }
  return csv;
}

// KEY=VALUE overrides as a suite entry's "set" object (a value that is not JSON is a string).
Json overrideObject(const std::vector<std::string>& overrides) {
  Json set = Json::object();
  for (const auto& ov : overrides) {
    auto [key, value] = core::parseAssignment(ov);
    set[key] = std::move(value);
  }
  return set;
}

// best.json: a suite of the tuned scenarios with the best parameters as overrides.
Json bestSuite(const TuneReport& rep, const std::vector<CaseSpec>& cases, const TuneOptions& o) {
  const std::string& out = o.out;
  Json suite;
  suite["name"] = fs::path(out).filename().string() + "_best";
  suite["description"] = fmt::format("Best parameters of `carbench tune` (objective {:.6g}, start {:.6g}, {} evaluations).",
                                     rep.evaluations[rep.best].objective, rep.evaluations[0].objective, rep.evaluations.size());
  suite["scenarios"] = Json::array();
  std::vector<std::string> done;
  for (const auto& c : cases) {
    const std::string entry_key = c.file + "\n" + fmt::format("{}", fmt::join(c.overrides, "\n"));
    if (std::find(done.begin(), done.end(), entry_key) != done.end()) continue;  // one entry per scenario, not per seed
    done.push_back(entry_key);
    Json set = overrideObject(c.overrides);
    for (const auto& p : rep.params) set[p.key] = rep.evaluations[rep.best].params[p.key];
    const std::string rel = fs::relative(fs::absolute(c.file), fs::absolute(out)).string();
    suite["scenarios"].push_back({{"file", rel}, {"set", set}});
  }
  if (!o.seeds.empty()) suite["seeds"] = o.seeds;  // a league: every entry with every tuned seed
  return suite;
}

// tune.json, evaluations.csv and best.json under `out`.
void writeTuneFolder(const TuneReport& rep, const std::vector<CaseSpec>& cases, const TuneOptions& o) {
  const std::string& out = o.out;
  core::createFolder(out);
  core::writeFileAtomic((fs::path(out) / "tune.json").string(), rep.json().dump(2) + "\n");
  core::writeFileAtomic((fs::path(out) / "evaluations.csv").string(), evaluationsCsv(rep));
  core::writeFileAtomic((fs::path(out) / "best.json").string(), bestSuite(rep, cases, o).dump(2) + "\n");
}

}  // namespace

TuneReport runTune(const TuneOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();  // timing only
  const std::vector<CaseSpec> cases = caseSpecs(o);
  TuneReport rep;
  rep.params = resolveTuneParams(o);
  rep.out = o.out;
  for (const auto& c : cases) rep.case_names.push_back(fmt::format("{} seed {}", c.name, c.seed));
  rep.jobs = workerCount(o.jobs, cases.size());
  checkTuneOut(o.out);

  std::vector<double> lo, hi, x0;
  for (const auto& p : rep.params) {
    lo.push_back(p.lo);
    hi.push_back(p.hi);
    x0.push_back(p.start);
  }
  const std::function<double(const std::vector<double>&)> objective = [&](const std::vector<double>& x) {
    TuneEvaluation e = evaluation(runCases(cases, rep.params, x, rep.jobs), rep.params, x, o);
    e.index = static_cast<int>(rep.evaluations.size());
    rep.evaluations.push_back(e);
    if (o.progress) o.progress(e, o.search.budget);
    return e.objective;
  };
  // minimizeBounded evaluates the start point first, so the report can say what the search gained.
  rep.stop_reason = minimizeBounded(lo, hi, x0, objective, o.search).stop_reason;
  rep.best = bestEvaluation(rep.evaluations);
  rep.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!o.out.empty()) writeTuneFolder(rep, cases, o);
  return rep;
}

std::string bestRerunCommand(const TuneOptions& o) {
  return fmt::format("carbench {} {}", o.seeds.empty() ? "run" : "sweep", (fs::path(o.out) / "best.json").string());
}

}  // namespace carbench::batch
