// The sweep report: heat maps (or line plots) per metric over one or two sweep axes, the best
// parameter combinations, and every case sorted by one metric.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>

#include <fmt/format.h>

#include "batch/gate.h"
#include "core/error.h"
#include "report/html.h"
#include "report/sections.h"
#include "report/svg_plot.h"
#include "scenario/metrics.h"
#include "scenario/results.h"

namespace carbench::report {

using core::Json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// An axis value as people write it: numbers in their shortest form, strings without quotes.
std::string valueText(const Json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) {
    const double d = v.get<double>();
    for (int digits = 1; digits <= 17; ++digits) {
      std::string s = fmt::format("{:.{}g}", d, digits);
      if (std::stod(s) == d) return s;
    }
  }
  return v.dump();
}

// One axis of the sweep: a grid axis (with its declared values), a random axis, any other
// parameter the cases carry, or "scenario" when a suite-based sweep mixes scenarios.
struct AxisDef {
  std::string key;
  std::string kind;  // "grid" | "random" | "scenario" | "param"
  std::vector<Json> declared;
};

// The value of an axis for one case (null when the case lacks it).
Json paramValue(const batch::CaseRecord& c, const std::string& key) {
  if (c.params.is_object() && c.params.contains(key)) return c.params[key];
  if (key == "scenario" && c.result.is_object() && c.result.contains("scenario")) return c.result["scenario"];
  return nullptr;
}

// The sweep's axes: sweep.json's "axes" ([{"key", "kind", "values"}], or names, or an object
// of name -> values), grid axes first; "scenario" when the cases come from several scenarios;
// then any other parameter the cases carry.
std::vector<AxisDef> sweepAxes(const batch::ResultsFolder& f) {
  std::vector<AxisDef> listed;
  auto known = [&](const std::string& k) {
    return std::any_of(listed.begin(), listed.end(), [&](const AxisDef& a) { return a.key == k; });
  };
  auto add = [&](AxisDef a) {
    if (!a.key.empty() && !known(a.key)) listed.push_back(std::move(a));
  };
  if (f.meta.is_object() && f.meta.contains("axes")) {
    const Json& axes = f.meta["axes"];
    if (axes.is_array()) {
      for (const auto& a : axes) {
        if (a.is_string()) {
          add({a.get<std::string>(), "param", {}});
        } else if (a.is_object()) {
          AxisDef d;
          for (const char* k : {"key", "name", "param", "parameter", "path"}) {
            if (a.contains(k) && a[k].is_string()) {
              d.key = a[k].get<std::string>();
              break;
            }
          }
          d.kind = a.contains("kind") && a["kind"].is_string() ? a["kind"].get<std::string>() : "param";
          if (a.contains("values") && a["values"].is_array()) {
            d.declared.assign(a["values"].begin(), a["values"].end());
            if (d.kind == "param") d.kind = "grid";
          }
          add(std::move(d));
        }
      }
    } else if (axes.is_object()) {
      for (auto it = axes.begin(); it != axes.end(); ++it) {
        AxisDef d{it.key(), "param", {}};
        if (it.value().is_array()) {
          d.declared.assign(it.value().begin(), it.value().end());
          d.kind = "grid";
        }
        add(std::move(d));
      }
    }
  }
  std::set<std::string> scenarios;
  for (const auto& c : f.cases) {
    if (c.result.is_object() && c.result.contains("scenario") && c.result["scenario"].is_string()) {
      scenarios.insert(c.result["scenario"].get<std::string>());
    }
  }
  std::vector<AxisDef> out;
  for (const auto& a : listed) {
    if (a.kind == "grid") out.push_back(a);
  }
  if (scenarios.size() > 1 && !known("scenario")) out.push_back({"scenario", "scenario", {}});
  for (const auto& a : listed) {
    if (a.kind != "grid") out.push_back(a);
  }
  for (const auto& c : f.cases) {
    if (!c.params.is_object()) continue;
    for (auto it = c.params.begin(); it != c.params.end(); ++it) {
      if (std::none_of(out.begin(), out.end(), [&](const AxisDef& a) { return a.key == it.key(); })) {
        out.push_back({it.key(), "param", {}});
      }
    }
  }
  return out;
}

// The distinct values of one axis, in order, and which category each case falls in. Numeric
// axes with many distinct values (random sampling) are binned into intervals of a nice width.
struct AxisCategories {
  std::string name;
  std::vector<std::string> labels;
  std::vector<double> positions;  // numeric axes: the value (or bin centre), for line plots
  bool numeric = true;
  bool binned = false;
  double bin_width = 0.0;     // binned: the width of one bin
  std::size_t distinct = 0;   // binned: how many distinct values the cases have
  // The axis title in plots: the name, and for a binned axis what a category is.
  std::string title() const {
    return binned ? fmt::format("{} (bins of {}, centres shown)", name, formatSignificant(bin_width, 3)) : name;
  }
  std::vector<int> of_case;  // -1: the case lacks this parameter
};

AxisCategories categorize(const AxisDef& axis, const std::vector<batch::CaseRecord>& cases) {
  AxisCategories a;
  a.name = axis.key;
  // Grid axes keep the order the sweep declares (values no case reached yet show as empty
  // cells); other values are sorted.
  std::vector<Json> values = axis.declared;
  for (const auto& v : values) a.numeric = a.numeric && v.is_number();
  std::vector<Json> extra;
  for (const auto& c : cases) {
    const Json v = paramValue(c, axis.key);
    if (v.is_null()) continue;
    if (std::find(values.begin(), values.end(), v) == values.end() && std::find(extra.begin(), extra.end(), v) == extra.end()) {
      extra.push_back(v);
    }
    a.numeric = a.numeric && v.is_number();
  }
  if (values.empty() && extra.empty()) a.numeric = false;
  if (a.numeric) {
    std::sort(extra.begin(), extra.end(), [](const Json& x, const Json& y) { return x.get<double>() < y.get<double>(); });
  } else {
    std::sort(extra.begin(), extra.end(), [](const Json& x, const Json& y) { return valueText(x) < valueText(y); });
  }
  values.insert(values.end(), extra.begin(), extra.end());
  constexpr std::size_t kMaxCategories = 12;
  if (a.numeric && axis.declared.empty() && values.size() > kMaxCategories) {
    a.binned = true;
    double lo = values.front().get<double>(), hi = lo;
    for (const auto& v : values) {
      lo = std::min(lo, v.get<double>());
      hi = std::max(hi, v.get<double>());
    }
    // Bins on nice edges (at most six of them), labelled by their centres.
    double w = niceStep(hi - lo, 4);
    auto binsFor = [&](double width) {
      return std::max(1, static_cast<int>(std::ceil((hi - std::floor(lo / width) * width) / width - 1e-9)));
    };
    while (binsFor(w) > 6) w = niceStep(2.2 * w, 1);
    const double first = std::floor(lo / w) * w;
    const int bins = binsFor(w);
    const int decimals = ticksWithStep(0, 0, w / 2).decimals;
    for (int b = 0; b < bins; ++b) {
      a.labels.push_back(formatFixed(first + (b + 0.5) * w, decimals));
      a.positions.push_back(first + (b + 0.5) * w);
    }
    a.bin_width = w;
    for (const auto& c : cases) {
      const Json v = paramValue(c, axis.key);
      a.of_case.push_back(v.is_null() ? -1 : std::clamp(static_cast<int>(std::floor((v.get<double>() - first) / w)), 0, bins - 1));
    }
    a.distinct = values.size();
    return a;
  }
  for (const auto& v : values) {
    a.labels.push_back(valueText(v));
    a.positions.push_back(a.numeric ? v.get<double>() : static_cast<double>(a.positions.size()));
  }
  for (const auto& c : cases) {
    const Json v = paramValue(c, axis.key);
    a.of_case.push_back(v.is_null() ? -1 : static_cast<int>(std::find(values.begin(), values.end(), v) - values.begin()));
  }
  return a;
}

bool caseOk(const batch::CaseRecord& c) { return scenario::runStatusOf(c.result).value_or(scenario::RunStatus::kOk) == scenario::RunStatus::kOk; }

std::string paramsKey(const batch::CaseRecord& c, const std::vector<std::string>& axes) {
  std::string key;
  for (const auto& a : axes) key += paramValue(c, a).dump() + "\x1f";
  return key;
}

std::string paramText(const batch::CaseRecord& c, const std::string& axis) {
  const Json v = paramValue(c, axis);
  return v.is_null() ? "-" : valueText(v);
}

std::string unitSuffix(const std::string& metric) {
  const auto info = metricInfo(metric);
  return info.unit.empty() ? "" : fmt::format(" [{}]", info.unit);
}

// Sorts by the metric, best first; cases without it last.
bool better(double a, double b, bool higher_is_better) {
  if (!std::isfinite(a)) return false;
  if (!std::isfinite(b)) return true;
  return higher_is_better ? a > b : a < b;
}

// The numeric metrics the cases have: scenario::metricNames() order first, then the others by name.
std::vector<std::string> sweepMetrics(const std::vector<batch::CaseRecord>& cases) {
  std::set<std::string> seen;
  for (const auto& c : cases) {
    if (!c.result.contains("metrics") || !c.result["metrics"].is_object()) continue;
    for (auto it = c.result["metrics"].begin(); it != c.result["metrics"].end(); ++it) {
      if (it.value().is_number()) seen.insert(it.key());
    }
  }
  std::vector<std::string> metrics;
  for (const auto& m : scenario::metricNames()) {
    if (seen.count(m) > 0) metrics.push_back(m);
  }
  for (const auto& m : seen) {
    if (std::find(metrics.begin(), metrics.end(), m) == metrics.end()) metrics.push_back(m);
  }
  return metrics;
}

// The metric the tables are sorted by (--sort); throws when no case has it.
std::string sortMetric(const batch::ResultsFolder& f, const ReportOptions& options, const std::vector<std::string>& metrics) {
  const std::string sort = options.sort_metric.empty() ? "lateral_rms_m" : options.sort_metric;
  if (!f.cases.empty() && std::find(metrics.begin(), metrics.end(), sort) == metrics.end()) {
    const std::string known = joinList(metrics);
    throw core::ConfigError(fmt::format("report --sort: no case of sweep {} has the metric '{}' (metrics: {})", f.name,
                                        sort, known.empty() ? "none" : known));
  }
  return sort;
}

// The plotted axes: --axes (checked), else the first two (sweepAxes lists grid axes first).
std::vector<std::string> plottedAxes(const batch::ResultsFolder& f, const ReportOptions& options,
                                     const std::vector<std::string>& all_axes) {
  std::vector<std::string> axes = options.axes;
  for (std::size_t i = 0; i < axes.size(); ++i) {
    if (std::find(all_axes.begin(), all_axes.end(), axes[i]) == all_axes.end()) {
      const std::string known = joinList(all_axes);
      throw core::ConfigError(fmt::format("report --axes: '{}' is not an axis of sweep {} (axes: {})", axes[i], f.name,
                                          known.empty() ? "none" : known));
    }
    if (std::find(axes.begin(), axes.begin() + static_cast<long>(i), axes[i]) != axes.begin() + static_cast<long>(i)) {
      throw core::ConfigError(fmt::format("report --axes: '{}' is named twice", axes[i]));
    }
  }
  if (axes.size() > 2) throw core::ConfigError("report --axes: name one or two axes (X,Y)");
  if (axes.empty()) {
    for (std::size_t i = 0; i < all_axes.size() && i < 2; ++i) axes.push_back(all_axes[i]);
  }
  return axes;
}

// What every section of one sweep page reads: the cases, their axes and metrics, and the
// choices of the command line.
struct SweepView {
  const batch::ResultsFolder& folder;
  const std::vector<batch::CaseRecord>& cases;
  std::vector<AxisDef> defs;
  std::vector<std::string> all_axes;  // the keys of defs
  std::vector<AxisCategories> cats;   // one per axis, in the same order
  std::vector<std::string> metrics;
  std::string sort;
  bool sort_higher = false;
  std::vector<std::string> axes;  // plotted: across (x), then up (y)
  std::string averaged;           // what a map's cell is the mean over

  const AxisCategories& cat(const std::string& axis) const {
    return cats[static_cast<std::size_t>(std::find(all_axes.begin(), all_axes.end(), axis) - all_axes.begin())];
  }
};

SweepView makeView(const batch::ResultsFolder& f, const ReportOptions& options) {
  SweepView v{f, f.cases, sweepAxes(f), {}, {}, {}, {}, false, {}, {}};
  for (const auto& d : v.defs) v.all_axes.push_back(d.key);
  v.metrics = sweepMetrics(f.cases);
  v.sort = sortMetric(f, options, v.metrics);
  v.sort_higher = metricInfo(v.sort).higher_is_better;
  v.axes = plottedAxes(f, options, v.all_axes);
  for (const auto& d : v.defs) v.cats.push_back(categorize(d, f.cases));
  std::vector<std::string> others;
  for (const auto& a : v.all_axes) {
    if (std::find(v.axes.begin(), v.axes.end(), a) == v.axes.end()) others.push_back(a);
  }
  v.averaged = others.empty() ? "seeds" : "seeds and " + joinList(others);
  return v;
}

struct CaseCounts {
  std::size_t passed = 0, failed_runs = 0, seeds = 0;
};

CaseCounts countCases(const std::vector<batch::CaseRecord>& cases) {
  CaseCounts n;
  std::set<std::int64_t> seeds;
  for (const auto& c : cases) {
    n.passed += casePass(c) ? 1 : 0;
    n.failed_runs += caseOk(c) ? 0 : 1;
    seeds.insert(c.seed);
  }
  n.seeds = seeds.size();
  return n;
}

// The line under the title: base scenario, version, case and seed counts, sweep hash, folder.
std::string metaLine(const batch::ResultsFolder& f, const CaseCounts& n) {
  const Json& meta = f.meta;
  std::string info;
  if (meta.contains("base") && meta["base"].is_string()) info += "base scenario " + meta["base"].get<std::string>() + " · ";
  if (meta.contains("version")) info += "carbench " + formatMetric(meta["version"]) + " · ";
  if (meta.contains("total") && meta["total"].is_number()) {
    info += fmt::format("{} of {} cases in this folder · ", f.cases.size(), meta["total"].get<long long>());
  } else {
    info += fmt::format("{} cases · ", f.cases.size());
  }
  info += fmt::format("{} seed{} · ", n.seeds, n.seeds == 1 ? "" : "s");
  if (meta.contains("sweep_sha256") && meta["sweep_sha256"].is_string()) {
    info += "sweep " + meta["sweep_sha256"].get<std::string>().substr(0, 12) + " · ";
  }
  return info + f.path;
}

// Every axis: its kind, its values, and whether it is plotted or averaged over.
void addAxesTable(const SweepView& v, Section& s) {
  Table t;
  t.headers = {"axis", "kind", "values", "in the plots"};
  t.cls = "axes";
  for (std::size_t i = 0; i < v.all_axes.size(); ++i) {
    const std::string& a = v.all_axes[i];
    const auto& c = v.cats[i];
    const std::string& def_kind = v.defs[i].kind;
    const std::string kind = def_kind == "scenario" ? "base scenario" : def_kind == "param" ? "parameter" : def_kind;
    std::string vals = joinList(c.labels);
    if (c.binned) {
      vals = fmt::format("{} sampled values, shown in bins of {} centred on {}", c.distinct,
                         formatSignificant(c.bin_width, 3), vals);
    }
    const bool plotted = std::find(v.axes.begin(), v.axes.end(), a) != v.axes.end();
    t.rows.push_back(textCells({a, kind, vals, plotted ? (a == v.axes[0] ? "plotted across (x)" : "plotted up (y)") : "averaged over"}));
  }
  if (!v.all_axes.empty()) s.html += "<h2>Axes</h2>\n" + renderHtmlTable(t);
}

// The header: where the cases come from, how many pass, the axes.
void addOverview(const SweepView& v, Section& s) {
  const CaseCounts n = countCases(v.cases);
  const std::size_t total = v.cases.size();
  s.html += fmt::format(R"(<p class="meta">{}</p>)", escapeXml(metaLine(v.folder, n)));
  s.html += fmt::format(R"(<p>{} <b>{} of {}</b> cases pass their criteria{}.</p>)",
                        badge(n.passed == total && total > 0, "ALL PASS", "FAILURES"), n.passed, total,
                        n.failed_runs > 0 ? fmt::format("; <b>{}</b> runs failed outright (not averaged into the maps)", n.failed_runs) : "");
  if (v.cases.empty()) s.html += R"(<p class="note">cases.jsonl holds no complete case yet.</p>)";
  addAxesTable(v, s);
  s.markdown += fmt::format("{} cases, {} pass their criteria, {} runs failed; seeds {}.\n\n", total, n.passed,
                            n.failed_runs, n.seeds);
  for (const auto& a : v.all_axes) s.markdown += fmt::format("- axis `{}`: {}\n", a, joinList(v.cat(a).labels));
  s.markdown += "\n";
}

// The plotted axes' categories: x across, y up (none for a single plotted axis).
struct Plane {
  const AxisCategories& x;
  const AxisCategories* y;
  std::size_t nx, ny;
};

Plane planeOf(const SweepView& v) {
  const AxisCategories& x = v.cat(v.axes[0]);
  const AxisCategories* y = v.axes.size() > 1 ? &v.cat(v.axes[1]) : nullptr;
  return {x, y, x.labels.size(), y != nullptr ? y->labels.size() : 1};
}

// One metric over the plane, [row][col]: the cases' sum, smallest and largest value, count,
// failed runs and mean; vmin > vmax when no cell has a value.
struct MetricGrid {
  std::vector<std::vector<double>> sum, lo, hi, mean, sumsq;
  std::vector<std::vector<int>> n, nfail;
  double vmin = std::numeric_limits<double>::infinity(), vmax = -std::numeric_limits<double>::infinity();
};

MetricGrid metricGrid(const SweepView& v, const Plane& pl, const std::string& metric) {
  const std::size_t nx = pl.nx, ny = pl.ny;
  MetricGrid g{std::vector<std::vector<double>>(ny, std::vector<double>(nx, 0.0)),
               std::vector<std::vector<double>>(ny, std::vector<double>(nx, kNaN)),
               std::vector<std::vector<double>>(ny, std::vector<double>(nx, kNaN)),
               std::vector<std::vector<double>>(ny, std::vector<double>(nx, kNaN)),
               std::vector<std::vector<double>>(ny, std::vector<double>(nx, 0.0)),
               std::vector<std::vector<int>>(ny, std::vector<int>(nx, 0)),
               std::vector<std::vector<int>>(ny, std::vector<int>(nx, 0))};
  for (std::size_t i = 0; i < v.cases.size(); ++i) {
    const int xi = pl.x.of_case[i];
    const int yi = pl.y != nullptr ? pl.y->of_case[i] : 0;
    if (xi < 0 || yi < 0) continue;
    if (!caseOk(v.cases[i])) {
      ++g.nfail[yi][xi];
      continue;
    }
    const double x = caseMetric(v.cases[i], metric);
    if (!std::isfinite(x)) continue;
    g.sum[yi][xi] += x;
    g.sumsq[yi][xi] += x * x;
    ++g.n[yi][xi];
    g.lo[yi][xi] = std::isnan(g.lo[yi][xi]) ? x : std::min(g.lo[yi][xi], x);
    g.hi[yi][xi] = std::isnan(g.hi[yi][xi]) ? x : std::max(g.hi[yi][xi], x);
  }
  for (std::size_t r = 0; r < ny; ++r) {
    for (std::size_t c = 0; c < nx; ++c) {
      if (g.n[r][c] > 0) {
        g.mean[r][c] = g.sum[r][c] / g.n[r][c];
        g.vmin = std::min(g.vmin, g.mean[r][c]);
        g.vmax = std::max(g.vmax, g.mean[r][c]);
      }
    }
  }
  return g;
}

// The spread of the cases within a cell (the seeds, and any axis averaged over): the RMS over
// the cells with two or more cases of their sample standard deviation; 0 when there is none.
double cellSpread(const MetricGrid& g) {
  double sum = 0;
  int cells = 0;
  for (std::size_t r = 0; r < g.n.size(); ++r) {
    for (std::size_t c = 0; c < g.n[r].size(); ++c) {
      const int n = g.n[r][c];
      if (n < 2) continue;
      const double var = std::max(0.0, (g.sumsq[r][c] - g.sum[r][c] * g.sum[r][c] / n) / (n - 1));
      sum += var;
      ++cells;
    }
  }
  return cells > 0 ? std::sqrt(sum / cells) : 0.0;
}

// The smallest difference a map shows: the larger of the cells' spread and the gate's default
// tolerance for the metric (batch::defaultGateConfig, max(abs, rel * |best|)).
struct Resolution {
  double spread = 0.0;
  batch::Tolerance tolerance;
  double absFloor() const { return std::max(spread, tolerance.abs); }
  double at(double best) const { return std::max(absFloor(), tolerance.rel * std::abs(best)); }
};

Resolution resolutionOf(const MetricGrid& g, const std::string& metric) {
  static const batch::GateConfig gate = batch::defaultGateConfig();
  Resolution r;
  r.spread = cellSpread(g);
  const auto it = gate.metrics.find(metric);
  if (it != gate.metrics.end() && it->second.direction != batch::Direction::kInformational) r.tolerance = it->second;
  return r;
}

std::string heatMapFigure(const SweepView& v, const Plane& pl, const MetricGrid& g, const std::string& metric,
                          const std::string& subtitle, ReportContext& ctx) {
  const AxisCategories& X = pl.x;
  const AxisCategories& Y = *pl.y;
  HeatMapSpec h;
  h.id = ctx.nextId("heat-" + metric);
  h.title = metric + unitSuffix(metric);
  h.subtitle = subtitle;
  h.x_label = X.title();
  h.y_label = Y.title();
  h.value_label = metric + unitSuffix(metric);
  h.x_categories = X.labels;
  h.y_categories = Y.labels;
  h.values = g.mean;
  h.higher_is_better = metricInfo(metric).higher_is_better;
  const Resolution res = resolutionOf(g, metric);
  h.resolution_abs = res.absFloor();
  h.resolution_rel = res.tolerance.rel;
  // Scenarios differ by more than the columns do: each row its own scale.
  h.per_row_scale = v.axes[1] == "scenario";
  h.tooltips.assign(pl.ny, std::vector<std::string>(pl.nx));
  h.labels.assign(pl.ny, std::vector<std::string>(pl.nx));
  for (std::size_t r = 0; r < pl.ny; ++r) {
    for (std::size_t c = 0; c < pl.nx; ++c) {
      const int n = g.n[r][c], nfail = g.nfail[r][c];
      h.tooltips[r][c] = fmt::format("{} = {}, {} = {}: {} = {} (mean of {} case{}{}{})", v.axes[0], X.labels[c], v.axes[1],
                                     Y.labels[r], metric, n > 0 ? formatSignificant(g.mean[r][c], 5) : "no data", n,
                                     n == 1 ? "" : "s",
                                     n > 1 ? fmt::format(", min {} max {}", formatSignificant(g.lo[r][c], 4), formatSignificant(g.hi[r][c], 4)) : "",
                                     nfail > 0 ? fmt::format("; {} failed", nfail) : "");
      if (nfail > 0) {
        h.labels[r][c] = n > 0 ? fmt::format("{} ({}✕)", formatSignificant(g.mean[r][c], 3), nfail)
                               : fmt::format("{} failed", nfail);
      }
    }
  }
  return fmt::format("<figure>{}</figure>\n", renderHeatMap(h));
}

std::string linePlotFigure(const Plane& pl, const MetricGrid& g, const std::string& metric, const std::string& subtitle,
                           ReportContext& ctx) {
  const AxisCategories& X = pl.x;
  PlotSpec p;
  p.id = ctx.nextId("line-" + metric);
  p.title = metric + unitSuffix(metric);
  p.subtitle = subtitle;
  p.x.label = X.title();
  if (!X.numeric || X.binned) {
    p.x.categories = X.labels;
  } else if (pl.nx > 0) {
    // A little room beyond the first and last value so their markers are not cut.
    const auto [lo_it, hi_it] = std::minmax_element(X.positions.begin(), X.positions.end());
    const double span = *hi_it - *lo_it;
    const double pad = span > 0 ? 0.04 * span : 0.5;
    p.x.has_min = p.x.has_max = true;
    p.x.min = *lo_it - pad;
    p.x.max = *hi_it + pad;
  }
  p.y.label = metric + unitSuffix(metric);
  p.width = 520;
  p.height = 300;
  std::vector<double> xs;
  for (std::size_t c = 0; c < pl.nx; ++c) xs.push_back(X.numeric && !X.binned ? X.positions[c] : static_cast<double>(c));
  p.series.push_back({"smallest case", xs, g.lo[0], "#9aa7c7", 1.0, "3 3", 1.0, false});
  p.series.push_back({"largest case", xs, g.hi[0], "#9aa7c7", 1.0, "3 3", 1.0, false});
  p.series.push_back({"mean", xs, g.mean[0], "#1f5fbf", 2.0, "", 1.0, true});
  return fmt::format("<figure>{}</figure>\n", renderPlot(p));
}

// The sort metric as a Markdown grid: rows top to bottom as in the heat map, or one row per value.
std::string sortGridMarkdown(const SweepView& v, const Plane& pl, const MetricGrid& g) {
  const auto cell = [&](std::size_t r, std::size_t c) { return g.n[r][c] > 0 ? formatSignificant(g.mean[r][c], 4) : "-"; };
  std::vector<std::string> headers = {pl.y != nullptr ? fmt::format("{} \\ {}", v.axes[1], v.axes[0]) : v.axes[0]};
  std::vector<std::vector<std::string>> rows;
  if (pl.y != nullptr) {
    headers.insert(headers.end(), pl.x.labels.begin(), pl.x.labels.end());
    for (std::size_t r = pl.ny; r-- > 0;) {
      std::vector<std::string> row = {pl.y->labels[r]};
      for (std::size_t c = 0; c < pl.nx; ++c) row.push_back(cell(r, c));
      rows.push_back(row);
    }
  } else {
    headers.push_back("mean " + v.sort);
    for (std::size_t c = 0; c < pl.nx; ++c) rows.push_back({pl.x.labels[c], cell(0, c)});
  }
  return fmt::format("## {} (mean over {})\n\n{}\n", v.sort, v.averaged, markdownTable(headers, rows));
}

// Whether two cells (of one row, with per_row) differ by more than the resolution at their best.
bool anyDifference(const MetricGrid& g, const Resolution& res, bool higher_is_better, bool per_row) {
  auto differs = [&](double lo, double hi) { return hi - lo > res.at(higher_is_better ? hi : lo); };
  if (!per_row) return differs(g.vmin, g.vmax);
  for (const auto& row : g.mean) {
    double lo = INFINITY, hi = -INFINITY;
    for (double x : row) {
      if (!std::isfinite(x)) continue;
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    if (lo <= hi && differs(lo, hi)) return true;
  }
  return false;
}

// What the colours of a map can show: differences beyond the seeds' spread or the gate tolerance.
std::string resolutionNote(const SweepView& v, const MetricGrid& g, const std::string& metric) {
  const Resolution res = resolutionOf(g, metric);
  const double best = metricInfo(metric).higher_is_better ? g.vmax : g.vmin;
  const double band = res.at(best);
  std::string why = fmt::format("seed spread {}", formatSignificant(res.spread, 2));
  if (res.tolerance.abs > 0 || res.tolerance.rel > 0) {
    why += fmt::format(", gate tolerance {}", formatSignificant(std::max(res.tolerance.abs, res.tolerance.rel * std::abs(best)), 2));
  }
  const bool per_row = v.axes.size() > 1 && v.axes[1] == "scenario";
  if (!anyDifference(g, res, metricInfo(metric).higher_is_better, per_row)) {
    return fmt::format("No two cells{} differ by more than {} ({}): one colour, no best.", per_row ? " of a row" : "",
                       formatSignificant(band, 2), why);
  }
  return fmt::format("Outlined and in one colour: within {} of the{} best ({}){}.", formatSignificant(band, 2),
                     per_row ? " row's" : "", why, per_row ? "; one colour scale per scenario (row)" : "");
}

// The metrics whose cells all print alike, which the maps leave out.
std::string constantNote(const std::vector<std::pair<std::string, double>>& constant) {
  std::string list;
  for (const auto& [m, x] : constant) {
    list += fmt::format("{}{} = {}{}", list.empty() ? "" : ", ", m, formatSignificant(x, 4),
                        metricInfo(m).unit.empty() ? "" : " " + metricInfo(m).unit);
  }
  return fmt::format(R"(<p class="note">The same in every cell to 3 significant digits (not plotted): {}.</p>)", escapeXml(list));
}

// For each metric a heat map over the two plotted axes (a line plot for one), and the sort
// metric's grid in the Markdown.
void addMetricMaps(const SweepView& v, ReportContext& ctx, Section& s) {
  const Plane pl = planeOf(v);
  s.html += pl.y != nullptr
                ? fmt::format("<h2>Metrics over {} and {}</h2>\n<p>Each cell is the mean over {} of the cases with those "
                              "two values (hover a cell for the count); runs that failed are left out of the mean and "
                              "counted in the cell's label.</p>\n",
                              escapeXml(v.axes[0]), escapeXml(v.axes[1]), escapeXml(v.averaged))
                : fmt::format("<h2>Metrics over {}</h2>\n<p>Each point is the mean over {}; the thin lines are the "
                              "smallest and largest case.</p>\n",
                              escapeXml(v.axes[0]), escapeXml(v.averaged));
  std::string maps, md_grid;
  std::vector<std::pair<std::string, double>> constant;
  for (const auto& metric : v.metrics) {
    const MetricGrid g = metricGrid(v, pl, metric);
    if (g.vmin > g.vmax) continue;  // no value anywhere
    // A metric whose cells all print alike says nothing as a map: list it instead.
    if (formatSignificant(g.vmin, 3) == formatSignificant(g.vmax, 3)) {
      constant.push_back({metric, g.vmin});
      continue;
    }
    const MetricInfo mi = metricInfo(metric);
    std::string subtitle = fmt::format("{}{}Mean over {}; {} is better.", mi.description,
                                       mi.description.empty() ? "" : ". ", v.averaged,
                                       mi.higher_is_better ? "higher" : "lower");
    if (pl.y != nullptr) subtitle += " " + resolutionNote(v, g, metric);
    maps += pl.y != nullptr ? heatMapFigure(v, pl, g, metric, subtitle, ctx) : linePlotFigure(pl, g, metric, subtitle, ctx);
    if (metric == v.sort) md_grid = sortGridMarkdown(v, pl, g);
  }
  s.html += "<div class=\"grid2\">\n" + maps + "</div>\n";
  if (!constant.empty()) s.html += constantNote(constant);
  s.markdown += md_grid;
}

// One combination of parameter values: its cases and the mean over them of the sort metric.
struct Combo {
  std::size_t first = 0;
  std::vector<std::size_t> members;
  double sum = 0.0;
  int n = 0, pass = 0;
  double mean() const { return n > 0 ? sum / n : kNaN; }
};

// The combinations, best mean first.
std::vector<Combo> bestCombos(const SweepView& v) {
  std::vector<Combo> combos;
  std::map<std::string, std::size_t> combo_of;
  for (std::size_t i = 0; i < v.cases.size(); ++i) {
    const std::string key = paramsKey(v.cases[i], v.all_axes);
    auto [it, fresh] = combo_of.emplace(key, combos.size());
    if (fresh) combos.push_back({i, {}, 0.0, 0, 0});
    Combo& c = combos[it->second];
    c.members.push_back(i);
    c.pass += casePass(v.cases[i]) ? 1 : 0;
    const double x = caseOk(v.cases[i]) ? caseMetric(v.cases[i], v.sort) : kNaN;
    if (std::isfinite(x)) {
      c.sum += x;
      ++c.n;
    }
  }
  std::stable_sort(combos.begin(), combos.end(),
                   [&](const Combo& a, const Combo& b) { return better(a.mean(), b.mean(), v.sort_higher); });
  return combos;
}

// A combination is ranked only when every one of its cases passed its criteria.
bool comboPassed(const Combo& c) { return c.n > 0 && c.pass == static_cast<int>(c.members.size()); }

// The first four case ids of a combination, and how many more there are.
std::string memberIds(const SweepView& v, const Combo& c) {
  std::string ids;
  for (std::size_t m = 0; m < c.members.size(); ++m) {
    if (m == 4) {
      ids += fmt::format(", … ({} more)", c.members.size() - 4);
      break;
    }
    ids += (ids.empty() ? "" : ", ") + v.cases[c.members[m]].id;
  }
  return ids;
}

// The ten best parameter combinations by the mean over seeds of the sort metric.
void addBestCombos(const SweepView& v, Section& s) {
  constexpr std::size_t kBest = 10;
  std::vector<Combo> combos = bestCombos(v);
  const std::size_t all = combos.size();
  combos.erase(std::remove_if(combos.begin(), combos.end(), [](const Combo& c) { return !comboPassed(c); }), combos.end());
  Table t;
  t.headers = {"rank"};
  t.numeric = {true};
  for (const auto& a : v.all_axes) {
    t.headers.push_back(a);
    t.numeric.push_back(v.cat(a).numeric);
  }
  t.headers.insert(t.headers.end(), {"mean " + v.sort + unitSuffix(v.sort), "cases", "pass", "case ids"});
  t.numeric.insert(t.numeric.end(), {true, true, true, false});
  std::vector<std::vector<std::string>> md;
  for (std::size_t k = 0; k < combos.size() && k < kBest; ++k) {
    const Combo& c = combos[k];
    std::vector<std::string> mdrow{std::to_string(k + 1)};
    for (const auto& a : v.all_axes) mdrow.push_back(paramText(v.cases[c.first], a));
    mdrow.insert(mdrow.end(), {c.n > 0 ? formatSignificant(c.mean(), 4) : "-", std::to_string(c.members.size()),
                               fmt::format("{} of {}", c.pass, c.members.size())});
    std::vector<Cell> row = textCells(mdrow);
    row.back().cls = c.pass == static_cast<int>(c.members.size()) ? "pass" : "fail";
    row.push_back({memberIds(v, c), "", "", "", ""});
    t.rows.push_back(std::move(row));
    md.push_back(std::move(mdrow));
  }
  const std::string unranked =
      all > combos.size() ? fmt::format(" {} of {} combinations had a case that failed its criteria (or a failed run) and are not ranked.",
                                        all - combos.size(), all)
                          : "";
  s.html += fmt::format("<h2>Best parameter combinations by {}</h2>\n<p>{} first; each row is the mean over the "
                        "seeds of one combination of parameter values whose cases all passed.{}</p>\n",
                        escapeXml(v.sort), v.sort_higher ? "Highest" : "Lowest", escapeXml(unranked));
  if (combos.empty()) s.html += R"(<p class="note">No combination passed in every case: nothing is ranked.</p>)";
  if (!combos.empty()) s.html += renderHtmlTable(t);
  std::vector<std::string> mdh = {"rank"};
  mdh.insert(mdh.end(), v.all_axes.begin(), v.all_axes.end());
  mdh.insert(mdh.end(), {"mean " + v.sort, "cases", "pass"});
  std::vector<bool> mdn(mdh.size(), true);
  s.markdown += fmt::format("## Best parameter combinations by {} ({} first, combinations whose cases all passed)\n\n{}{}\n",
                            v.sort, v.sort_higher ? "highest" : "lowest", unranked.empty() ? "" : unranked.substr(1) + "\n\n",
                            combos.empty() ? "No combination passed in every case.\n" : markdownTable(mdh, md, mdn));
}

// The metric columns of the all-cases table: the sort metric, then the usual ones the cases have.
std::vector<std::string> shownMetrics(const SweepView& v) {
  std::vector<std::string> shown = {v.sort};
  for (const char* m : {"lateral_rms_m", "lateral_max_m", "yaw_rms_rad", "cmd_jitter_std_rad_s", "est_position_rms_m", "completed"}) {
    if (std::find(shown.begin(), shown.end(), m) == shown.end() && std::find(v.metrics.begin(), v.metrics.end(), m) != v.metrics.end()) {
      shown.push_back(m);
    }
  }
  return shown;
}

// The all-cases table's header: #, case, the axes, seed, result, the shown metrics.
Table allCasesTable(const SweepView& v, const std::vector<std::string>& shown) {
  Table t;
  t.sortable = true;
  t.cls = "cases";
  t.headers = {"#", "case"};
  t.numeric = {true, false};
  for (const auto& a : v.all_axes) {
    t.headers.push_back(a);
    t.numeric.push_back(v.cat(a).numeric);
  }
  t.headers.insert(t.headers.end(), {"seed", "result"});
  t.numeric.insert(t.numeric.end(), {true, false});
  for (const auto& m : shown) {
    t.headers.push_back(m + unitSuffix(m));
    t.numeric.push_back(true);
  }
  t.header_titles.resize(t.headers.size());
  for (std::size_t i = 0; i < shown.size(); ++i) t.header_titles[t.headers.size() - shown.size() + i] = metricInfo(shown[i]).description;
  return t;
}

// Every case, sorted by the sort metric.
void addAllCases(const SweepView& v, Section& s) {
  std::vector<std::size_t> order(v.cases.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return better(caseMetric(v.cases[a], v.sort), caseMetric(v.cases[b], v.sort), v.sort_higher);
  });
  const std::vector<std::string> shown = shownMetrics(v);
  Table t = allCasesTable(v, shown);
  std::vector<std::vector<std::string>> md;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto& c = v.cases[order[k]];
    const bool ok = caseOk(c), pass = casePass(c);
    const std::string verdict = !ok ? "run failed" : pass ? "pass" : "FAIL";
    std::vector<Cell> row{{std::to_string(k + 1), "", "", std::to_string(k + 1), ""}, {c.id, "", "", "", ""}};
    std::vector<std::string> mdrow{std::to_string(k + 1), c.id};
    for (const auto& a : v.all_axes) {
      const std::string x = paramText(c, a);
      row.push_back({x, "", "", v.cat(a).numeric && x != "-" ? x : "", ""});
      mdrow.push_back(x);
    }
    row.push_back({std::to_string(c.seed), "", "", "", ""});
    row.push_back({verdict, "", pass ? "pass" : "fail", pass ? "1" : "0", ok ? "" : c.result.value("reason", std::string())});
    mdrow.push_back(std::to_string(c.seed));
    mdrow.push_back(pass ? verdict : "**" + verdict + "**");
    for (const auto& m : shown) {
      const double x = caseMetric(c, m);
      row.push_back({std::isfinite(x) ? formatSignificant(x, 4) : "-", "", "", std::isfinite(x) ? formatSignificant(x, 12) : "", ""});
      mdrow.push_back(std::isfinite(x) ? formatSignificant(x, 4) : "-");
    }
    t.rows.push_back(std::move(row));
    t.row_classes.push_back(pass ? "" : "v-criteria_failed");
    md.push_back(std::move(mdrow));
  }
  s.html += fmt::format("<h2>All cases, sorted by {}</h2>\n<p>{} first (cases without the metric last). With "
                        "JavaScript on, a click on a column header re-sorts the table.</p>\n",
                        escapeXml(v.sort), v.sort_higher ? "Highest" : "Lowest");
  s.html += renderHtmlTable(t);
  std::vector<std::string> mdh = {"#", "case"};
  mdh.insert(mdh.end(), v.all_axes.begin(), v.all_axes.end());
  mdh.insert(mdh.end(), {"seed", "result"});
  mdh.insert(mdh.end(), shown.begin(), shown.end());
  std::vector<bool> mdn(mdh.size(), true);
  mdn[1] = false;
  s.markdown += fmt::format("## All cases, sorted by {}\n\n{}\n", v.sort, markdownTable(mdh, md, mdn));
}

}  // namespace

double caseMetric(const batch::CaseRecord& c, const std::string& metric) {
  if (!c.result.contains("metrics") || !c.result["metrics"].is_object()) return kNaN;
  const Json& m = c.result["metrics"];
  if (!m.contains(metric) || !m[metric].is_number()) return kNaN;
  return m[metric].get<double>();
}

bool casePass(const batch::CaseRecord& c) { return c.result.value("pass", false); }

Section sweepSections(const batch::ResultsFolder& f, ReportContext& ctx) {
  const SweepView v = makeView(f, ctx.options());
  Section s;
  addOverview(v, s);
  if (hasLeagueAxis(f)) {
    const Section league = leagueSections(f);
    s.html += league.html;
    s.markdown += league.markdown;
  }
  if (!v.axes.empty() && !v.cases.empty()) {
    addMetricMaps(v, ctx, s);
  } else if (v.all_axes.empty() && !v.cases.empty()) {
    s.html += R"(<p class="note">The cases carry no parameters (a sweep over seeds only): no maps, only the tables.</p>)";
  }
  addBestCombos(v, s);
  addAllCases(v, s);
  return s;
}

}  // namespace carbench::report
