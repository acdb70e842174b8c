// The sweep report: heat maps (or line plots) per metric over one or two sweep axes, the best
// parameter combinations, and every case sorted by one metric.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>

#include <fmt/format.h>

#include "core/error.h"
#include "report/html.h"
#include "report/sections.h"
#include "report/svg_plot.h"
#include "scenario/metrics.h"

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

bool caseOk(const batch::CaseRecord& c) { return c.result.value("status", std::string("ok")) == "ok"; }
bool casePass(const batch::CaseRecord& c) { return c.result.value("pass", false); }

double metricOf(const batch::CaseRecord& c, const std::string& metric) {
  if (!c.result.contains("metrics") || !c.result["metrics"].is_object()) return kNaN;
  const Json& m = c.result["metrics"];
  if (!m.contains(metric) || !m[metric].is_number()) return kNaN;
  return m[metric].get<double>();
}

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

}  // namespace

Section sweepSections(const batch::ResultsFolder& f, ReportContext& ctx) {
  const auto& options = ctx.options();
  const auto& cases = f.cases;
  Section s;
  const std::vector<AxisDef> defs = sweepAxes(f);
  std::vector<std::string> all_axes;
  for (const auto& d : defs) all_axes.push_back(d.key);

  // Which metrics exist.
  std::vector<std::string> metrics;
  {
    std::set<std::string> seen;
    for (const auto& c : cases) {
      if (!c.result.contains("metrics") || !c.result["metrics"].is_object()) continue;
      for (auto it = c.result["metrics"].begin(); it != c.result["metrics"].end(); ++it) {
        if (it.value().is_number()) seen.insert(it.key());
      }
    }
    for (const auto& m : scenario::metricNames()) {
      if (seen.count(m) > 0) metrics.push_back(m);
    }
    for (const auto& m : seen) {
      if (std::find(metrics.begin(), metrics.end(), m) == metrics.end()) metrics.push_back(m);
    }
  }
  const std::string sort = options.sort_metric.empty() ? "lateral_rms_m" : options.sort_metric;
  if (!cases.empty() && std::find(metrics.begin(), metrics.end(), sort) == metrics.end()) {
    std::string known;
    for (const auto& m : metrics) known += (known.empty() ? "" : ", ") + m;
    throw core::ConfigError(fmt::format("report --sort: no case of sweep {} has the metric '{}' (metrics: {})", f.name,
                                        sort, known.empty() ? "none" : known));
  }
  const bool sort_higher = metricInfo(sort).higher_is_better;

  // The plotted axes.
  std::vector<std::string> axes = options.axes;
  for (std::size_t i = 0; i < axes.size(); ++i) {
    if (std::find(all_axes.begin(), all_axes.end(), axes[i]) == all_axes.end()) {
      std::string known;
      for (const auto& a : all_axes) known += (known.empty() ? "" : ", ") + a;
      throw core::ConfigError(fmt::format("report --axes: '{}' is not an axis of sweep {} (axes: {})", axes[i], f.name,
                                          known.empty() ? "none" : known));
    }
    if (std::find(axes.begin(), axes.begin() + static_cast<long>(i), axes[i]) != axes.begin() + static_cast<long>(i)) {
      throw core::ConfigError(fmt::format("report --axes: '{}' is named twice", axes[i]));
    }
  }
  if (axes.size() > 2) throw core::ConfigError("report --axes: name one or two axes (X,Y)");
  if (axes.empty()) {
    // The first two grid axes (sweepAxes lists them first), else whatever there is.
    for (std::size_t i = 0; i < all_axes.size() && i < 2; ++i) axes.push_back(all_axes[i]);
  }

  // Header.
  std::size_t passed = 0, failed_runs = 0;
  std::set<std::int64_t> seeds;
  for (const auto& c : cases) {
    passed += casePass(c) ? 1 : 0;
    failed_runs += caseOk(c) ? 0 : 1;
    seeds.insert(c.seed);
  }
  const Json& meta = f.meta;
  std::string info;
  if (meta.contains("base") && meta["base"].is_string()) info += "base scenario " + meta["base"].get<std::string>() + " · ";
  if (meta.contains("version")) info += "carbench " + formatMetric(meta["version"]) + " · ";
  if (meta.contains("total") && meta["total"].is_number()) {
    info += fmt::format("{} of {} cases in this folder · ", cases.size(), meta["total"].get<long long>());
  } else {
    info += fmt::format("{} cases · ", cases.size());
  }
  info += fmt::format("{} seed{} · ", seeds.size(), seeds.size() == 1 ? "" : "s");
  if (meta.contains("sweep_sha256") && meta["sweep_sha256"].is_string()) {
    info += "sweep " + meta["sweep_sha256"].get<std::string>().substr(0, 12) + " · ";
  }
  info += f.path;
  s.html += fmt::format(R"(<p class="meta">{}</p>)", escapeXml(info));
  s.html += fmt::format(R"(<p>{} <b>{} of {}</b> cases pass their criteria{}.</p>)", badge(passed == cases.size() && !cases.empty(), "ALL PASS", "FAILURES"),
                        passed, cases.size(),
                        failed_runs > 0 ? fmt::format("; <b>{}</b> runs failed outright (not averaged into the maps)", failed_runs) : "");
  if (cases.empty()) s.html += R"(<p class="note">cases.jsonl holds no complete case yet.</p>)";

  std::vector<AxisCategories> cats;
  for (const auto& d : defs) cats.push_back(categorize(d, cases));
  auto catOf = [&](const std::string& axis) -> const AxisCategories& {
    return cats[static_cast<std::size_t>(std::find(all_axes.begin(), all_axes.end(), axis) - all_axes.begin())];
  };
  {
    Table t;
    t.headers = {"axis", "kind", "values", "in the plots"};
    t.cls = "axes";
    for (std::size_t i = 0; i < all_axes.size(); ++i) {
      const std::string& a = all_axes[i];
      const auto& c = cats[i];
      const std::string kind = defs[i].kind == "scenario" ? "base scenario" : defs[i].kind == "param" ? "parameter" : defs[i].kind;
      std::string vals;
      for (const auto& l : c.labels) vals += (vals.empty() ? "" : ", ") + l;
      if (c.binned) {
        vals = fmt::format("{} sampled values, shown in bins of {} centred on {}", c.distinct,
                           formatSignificant(c.bin_width, 3), vals);
      }
      const bool plotted = std::find(axes.begin(), axes.end(), a) != axes.end();
      t.rows.push_back({{a, "", "", "", ""}, {kind, "", "", "", ""}, {vals, "", "", "", ""}, {plotted ? (a == axes[0] ? "plotted across (x)" : "plotted up (y)") : "averaged over", "", "", "", ""}});
    }
    if (!all_axes.empty()) s.html += "<h2>Axes</h2>\n" + renderHtmlTable(t);
  }
  s.markdown += fmt::format("{} cases, {} pass their criteria, {} runs failed; seeds {}.\n\n", cases.size(), passed,
                            failed_runs, seeds.size());
  for (const auto& a : all_axes) {
    std::string vals;
    for (const auto& l : catOf(a).labels) vals += (vals.empty() ? "" : ", ") + l;
    s.markdown += fmt::format("- axis `{}`: {}\n", a, vals);
  }
  s.markdown += "\n";
  if (hasLeagueAxis(f)) {
    const Section league = leagueSections(f);
    s.html += league.html;
    s.markdown += league.markdown;
  }

  // Heat maps / line plots.
  std::vector<std::string> others;
  for (const auto& a : all_axes) {
    if (std::find(axes.begin(), axes.end(), a) == axes.end()) others.push_back(a);
  }
  const std::string averaged = others.empty() ? "seeds" : "seeds and " + [&] {
    std::string o;
    for (const auto& a : others) o += (o.empty() ? "" : ", ") + a;
    return o;
  }();
  std::vector<std::pair<std::string, double>> constant;
  std::string md_grid;
  if (!axes.empty() && !cases.empty()) {
    const AxisCategories& X = catOf(axes[0]);
    const AxisCategories* Y = axes.size() > 1 ? &catOf(axes[1]) : nullptr;
    const std::size_t nx = X.labels.size(), ny = Y != nullptr ? Y->labels.size() : 1;
    s.html += axes.size() > 1
                  ? fmt::format("<h2>Metrics over {} and {}</h2>\n<p>Each cell is the mean over {} of the cases with those "
                                "two values (hover a cell for the count); runs that failed are left out of the mean and "
                                "counted in the cell's label.</p>\n",
                                escapeXml(axes[0]), escapeXml(axes[1]), escapeXml(averaged))
                  : fmt::format("<h2>Metrics over {}</h2>\n<p>Each point is the mean over {}; the thin lines are the "
                                "smallest and largest case.</p>\n",
                                escapeXml(axes[0]), escapeXml(averaged));
    std::string maps;
    for (const auto& metric : metrics) {
      std::vector<std::vector<double>> sum(ny, std::vector<double>(nx, 0.0)), lo(ny, std::vector<double>(nx, kNaN)),
          hi(ny, std::vector<double>(nx, kNaN));
      std::vector<std::vector<int>> n(ny, std::vector<int>(nx, 0)), nfail(ny, std::vector<int>(nx, 0));
      for (std::size_t i = 0; i < cases.size(); ++i) {
        const int xi = X.of_case[i];
        const int yi = Y != nullptr ? Y->of_case[i] : 0;
        if (xi < 0 || yi < 0) continue;
        if (!caseOk(cases[i])) {
          ++nfail[yi][xi];
          continue;
        }
        const double v = metricOf(cases[i], metric);
        if (!std::isfinite(v)) continue;
        sum[yi][xi] += v;
        ++n[yi][xi];
        lo[yi][xi] = std::isnan(lo[yi][xi]) ? v : std::min(lo[yi][xi], v);
        hi[yi][xi] = std::isnan(hi[yi][xi]) ? v : std::max(hi[yi][xi], v);
      }
      std::vector<std::vector<double>> mean(ny, std::vector<double>(nx, kNaN));
      double vmin = std::numeric_limits<double>::infinity(), vmax = -vmin;
      for (std::size_t r = 0; r < ny; ++r) {
        for (std::size_t c = 0; c < nx; ++c) {
          if (n[r][c] > 0) {
            mean[r][c] = sum[r][c] / n[r][c];
            vmin = std::min(vmin, mean[r][c]);
            vmax = std::max(vmax, mean[r][c]);
          }
        }
      }
      if (vmin > vmax) continue;  // no value anywhere
      // A metric whose cells all print alike says nothing as a map: list it instead.
      if (formatSignificant(vmin, 3) == formatSignificant(vmax, 3)) {
        constant.push_back({metric, vmin});
        continue;
      }
      const MetricInfo mi = metricInfo(metric);
      const std::string title = metric + unitSuffix(metric);
      const std::string subtitle = fmt::format("{}{}Mean over {}; {} is better{}.", mi.description,
                                               mi.description.empty() ? "" : ". ", averaged,
                                               mi.higher_is_better ? "higher" : "lower",
                                               Y != nullptr ? "; best cell outlined" : "");
      if (Y != nullptr) {
        HeatMapSpec h;
        h.id = ctx.nextId("heat-" + metric);
        h.title = title;
        h.subtitle = subtitle;
        h.x_label = X.title();
        h.y_label = Y->title();
        h.value_label = metric + unitSuffix(metric);
        h.x_categories = X.labels;
        h.y_categories = Y->labels;
        h.values = mean;
        h.higher_is_better = mi.higher_is_better;
        h.tooltips.assign(ny, std::vector<std::string>(nx));
        h.labels.assign(ny, std::vector<std::string>(nx));
        for (std::size_t r = 0; r < ny; ++r) {
          for (std::size_t c = 0; c < nx; ++c) {
            h.tooltips[r][c] = fmt::format("{} = {}, {} = {}: {} = {} (mean of {} case{}{}{})", axes[0], X.labels[c], axes[1],
                                           Y->labels[r], metric, n[r][c] > 0 ? formatSignificant(mean[r][c], 5) : "no data",
                                           n[r][c], n[r][c] == 1 ? "" : "s",
                                           n[r][c] > 1 ? fmt::format(", min {} max {}", formatSignificant(lo[r][c], 4), formatSignificant(hi[r][c], 4)) : "",
                                           nfail[r][c] > 0 ? fmt::format("; {} failed", nfail[r][c]) : "");
            if (nfail[r][c] > 0) {
              h.labels[r][c] = n[r][c] > 0 ? fmt::format("{} ({}✕)", formatSignificant(mean[r][c], 3), nfail[r][c])
                                           : fmt::format("{} failed", nfail[r][c]);
            }
          }
        }
        maps += fmt::format("<figure>{}</figure>\n", renderHeatMap(h));
      } else {
        PlotSpec p;
        p.id = ctx.nextId("line-" + metric);
        p.title = title;
        p.subtitle = subtitle;
        p.x.label = X.title();
        if (!X.numeric || X.binned) {
          p.x.categories = X.labels;
        } else if (nx > 0) {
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
        std::vector<double> xs, m0, l0, h0;
        for (std::size_t c = 0; c < nx; ++c) {
          xs.push_back(X.numeric && !X.binned ? X.positions[c] : static_cast<double>(c));
          m0.push_back(mean[0][c]);
          l0.push_back(lo[0][c]);
          h0.push_back(hi[0][c]);
        }
        p.series.push_back({"smallest case", xs, l0, "#9aa7c7", 1.0, "3 3", 1.0, false});
        p.series.push_back({"largest case", xs, h0, "#9aa7c7", 1.0, "3 3", 1.0, false});
        p.series.push_back({"mean", xs, m0, "#1f5fbf", 2.0, "", 1.0, true});
        maps += fmt::format("<figure>{}</figure>\n", renderPlot(p));
      }
      if (metric == sort) {
        // The sort metric as a Markdown grid too.
        std::vector<std::string> headers = {Y != nullptr ? fmt::format("{} \\ {}", axes[1], axes[0]) : axes[0]};
        std::vector<std::vector<std::string>> rows;
        if (Y != nullptr) {
          headers.insert(headers.end(), X.labels.begin(), X.labels.end());
          for (std::size_t r = ny; r-- > 0;) {
            std::vector<std::string> row = {Y->labels[r]};
            for (std::size_t c = 0; c < nx; ++c) row.push_back(n[r][c] > 0 ? formatSignificant(mean[r][c], 4) : "-");
            rows.push_back(row);
          }
        } else {
          headers.push_back("mean " + metric);
          for (std::size_t c = 0; c < nx; ++c) rows.push_back({X.labels[c], n[0][c] > 0 ? formatSignificant(mean[0][c], 4) : "-"});
        }
        md_grid = fmt::format("## {} (mean over {})\n\n{}\n", sort, averaged, markdownTable(headers, rows));
      }
    }
    s.html += "<div class=\"grid2\">\n" + maps + "</div>\n";
    if (!constant.empty()) {
      std::string list;
      for (const auto& [m, v] : constant) list += fmt::format("{}{} = {}{}", list.empty() ? "" : ", ", m, formatSignificant(v, 4), metricInfo(m).unit.empty() ? "" : " " + metricInfo(m).unit);
      s.html += fmt::format(R"(<p class="note">The same in every cell to 3 significant digits (not plotted): {}.</p>)", escapeXml(list));
    }
  } else if (all_axes.empty() && !cases.empty()) {
    s.html += R"(<p class="note">The cases carry no parameters (a sweep over seeds only): no maps, only the tables.</p>)";
  }
  s.markdown += md_grid;

  // Best parameter combinations (mean over seeds of the sort metric).
  struct Combo {
    std::size_t first = 0;
    std::vector<std::size_t> members;
    double sum = 0.0;
    int n = 0, pass = 0;
    double mean() const { return n > 0 ? sum / n : kNaN; }
  };
  std::vector<Combo> combos;
  std::map<std::string, std::size_t> combo_of;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string key = paramsKey(cases[i], all_axes);
    auto [it, fresh] = combo_of.emplace(key, combos.size());
    if (fresh) combos.push_back({i, {}, 0.0, 0, 0});
    Combo& c = combos[it->second];
    c.members.push_back(i);
    c.pass += casePass(cases[i]) ? 1 : 0;
    const double v = caseOk(cases[i]) ? metricOf(cases[i], sort) : kNaN;
    if (std::isfinite(v)) {
      c.sum += v;
      ++c.n;
    }
  }
  std::stable_sort(combos.begin(), combos.end(), [&](const Combo& a, const Combo& b) { return better(a.mean(), b.mean(), sort_higher); });
  {
    constexpr std::size_t kBest = 10;
    Table t;
    t.headers = {"rank"};
    t.numeric = {true};
    for (const auto& a : all_axes) {
      t.headers.push_back(a);
      t.numeric.push_back(catOf(a).numeric);
    }
    t.headers.insert(t.headers.end(), {"mean " + sort + unitSuffix(sort), "cases", "pass", "case ids"});
    t.numeric.insert(t.numeric.end(), {true, true, true, false});
    std::vector<std::vector<std::string>> md;
    for (std::size_t k = 0; k < combos.size() && k < kBest; ++k) {
      const Combo& c = combos[k];
      std::vector<Cell> row{{std::to_string(k + 1), "", "", "", ""}};
      std::vector<std::string> mdrow{std::to_string(k + 1)};
      for (const auto& a : all_axes) {
        row.push_back({paramText(cases[c.first], a), "", "", "", ""});
        mdrow.push_back(paramText(cases[c.first], a));
      }
      std::string ids;
      for (std::size_t m = 0; m < c.members.size(); ++m) {
        if (m == 4) {
          ids += fmt::format(", … ({} more)", c.members.size() - 4);
          break;
        }
        ids += (ids.empty() ? "" : ", ") + cases[c.members[m]].id;
      }
      const std::string mean = c.n > 0 ? formatSignificant(c.mean(), 4) : "-";
      const std::string pass = fmt::format("{} of {}", c.pass, c.members.size());
      row.push_back({mean, "", "", "", ""});
      row.push_back({std::to_string(c.members.size()), "", "", "", ""});
      row.push_back({pass, "", c.pass == static_cast<int>(c.members.size()) ? "pass" : "fail", "", ""});
      row.push_back({ids, "", "", "", ""});
      mdrow.insert(mdrow.end(), {mean, std::to_string(c.members.size()), pass});
      t.rows.push_back(std::move(row));
      md.push_back(std::move(mdrow));
    }
    s.html += fmt::format("<h2>Best parameter combinations by {}</h2>\n<p>{} first; each row is the mean over the "
                          "seeds of one combination of parameter values.</p>\n",
                          escapeXml(sort), sort_higher ? "Highest" : "Lowest");
    s.html += renderHtmlTable(t);
    std::vector<std::string> mdh = {"rank"};
    mdh.insert(mdh.end(), all_axes.begin(), all_axes.end());
    mdh.insert(mdh.end(), {"mean " + sort, "cases", "pass"});
    std::vector<bool> mdn(mdh.size(), true);
    s.markdown += fmt::format("## Best parameter combinations by {} ({} first)\n\n{}\n", sort,
                              sort_higher ? "highest" : "lowest", markdownTable(mdh, md, mdn));
  }

  // Every case, sorted by the metric.
  {
    std::vector<std::size_t> order(cases.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return better(metricOf(cases[a], sort), metricOf(cases[b], sort), sort_higher);
    });
    std::vector<std::string> shown = {sort};
    for (const char* m : {"lateral_rms_m", "lateral_max_m", "yaw_rms_rad", "cmd_jitter_std_rad_s", "est_position_rms_m", "completed"}) {
      if (std::find(shown.begin(), shown.end(), m) == shown.end() && std::find(metrics.begin(), metrics.end(), m) != metrics.end()) {
        shown.push_back(m);
      }
    }
    Table t;
    t.sortable = true;
    t.cls = "cases";
    t.headers = {"#", "case"};
    t.numeric = {true, false};
    for (const auto& a : all_axes) {
      t.headers.push_back(a);
      t.numeric.push_back(catOf(a).numeric);
    }
    t.headers.insert(t.headers.end(), {"seed", "result"});
    t.numeric.insert(t.numeric.end(), {true, false});
    for (const auto& m : shown) {
      t.headers.push_back(m + unitSuffix(m));
      t.numeric.push_back(true);
    }
    t.header_titles.resize(t.headers.size());
    for (std::size_t i = 0; i < shown.size(); ++i) t.header_titles[t.headers.size() - shown.size() + i] = metricInfo(shown[i]).description;
    std::vector<std::vector<std::string>> md;
    for (std::size_t k = 0; k < order.size(); ++k) {
      const auto& c = cases[order[k]];
      const bool ok = caseOk(c), pass = casePass(c);
      const std::string verdict = !ok ? "run failed" : pass ? "pass" : "FAIL";
      std::vector<Cell> row{{std::to_string(k + 1), "", "", std::to_string(k + 1), ""}, {c.id, "", "", "", ""}};
      std::vector<std::string> mdrow{std::to_string(k + 1), c.id};
      for (const auto& a : all_axes) {
        const std::string v = paramText(c, a);
        row.push_back({v, "", "", catOf(a).numeric && v != "-" ? v : "", ""});
        mdrow.push_back(v);
      }
      row.push_back({std::to_string(c.seed), "", "", "", ""});
      row.push_back({verdict, "", pass ? "pass" : "fail", pass ? "1" : "0", ok ? "" : c.result.value("reason", std::string())});
      mdrow.push_back(std::to_string(c.seed));
      mdrow.push_back(pass ? verdict : "**" + verdict + "**");
      for (const auto& m : shown) {
        const double v = metricOf(c, m);
        row.push_back({std::isfinite(v) ? formatSignificant(v, 4) : "-", "", "", std::isfinite(v) ? formatSignificant(v, 12) : "", ""});
        mdrow.push_back(std::isfinite(v) ? formatSignificant(v, 4) : "-");
      }
      t.rows.push_back(std::move(row));
      t.row_classes.push_back(pass ? "" : "v-criteria_failed");
      md.push_back(std::move(mdrow));
    }
    s.html += fmt::format("<h2>All cases, sorted by {}</h2>\n<p>{} first (cases without the metric last). With "
                          "JavaScript on, a click on a column header re-sorts the table.</p>\n",
                          escapeXml(sort), sort_higher ? "Highest" : "Lowest");
    s.html += renderHtmlTable(t);
    std::vector<std::string> mdh = {"#", "case"};
    mdh.insert(mdh.end(), all_axes.begin(), all_axes.end());
    mdh.insert(mdh.end(), {"seed", "result"});
    mdh.insert(mdh.end(), shown.begin(), shown.end());
    std::vector<bool> mdn(mdh.size(), true);
    mdn[1] = false;
    s.markdown += fmt::format("## All cases, sorted by {}\n\n{}\n", sort, markdownTable(mdh, md, mdn));
  }
  return s;
}

}  // namespace carbench::report
