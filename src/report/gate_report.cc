// The gate report: the verdict, the warnings, and every compared metric, regressions first.
#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "core/error.h"
#include "report/html.h"
#include "report/sections.h"
#include "report/svg_plot.h"

namespace carbench::report {

using core::Json;

namespace {

int rank(const std::string& verdict) {
  if (verdict == "regressed") return 0;
  if (verdict == "criteria_failed") return 1;
  if (verdict == "missing") return 2;
  if (verdict == "improved") return 3;
  if (verdict == "ok") return 4;
  return 2;  // a verdict this version does not know: shown with the failures, not hidden
}

std::string textOf(const Json& row, const char* key) {
  if (!row.contains(key)) return "";
  const Json& v = row[key];
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return "";
  return v.dump();
}

std::string numberText(const Json& row, const char* key) {
  if (!row.contains(key) || row[key].is_null()) return "-";
  if (!row[key].is_number()) return textOf(row, key);
  return formatSignificant(row[key].get<double>(), 5);
}

std::string deltaText(const Json& row) {
  if (!row.contains("delta") || !row["delta"].is_number()) return "-";
  const double d = row["delta"].get<double>();
  std::string out = (d > 0 ? "+" : "") + formatSignificant(d, 4);
  if (row.contains("baseline") && row["baseline"].is_number() && row["baseline"].get<double>() != 0.0) {
    out += fmt::format(" ({:+.1f}%)", 100.0 * d / std::abs(row["baseline"].get<double>()));
  }
  return out;
}

std::string toleranceText(const Json& row) {
  if (!row.contains("tolerance") || !row["tolerance"].is_object()) return "";
  const Json& t = row["tolerance"];
  std::string out;
  if (t.contains("abs") && t["abs"].is_number()) out += "abs " + formatSignificant(t["abs"].get<double>(), 3);
  if (t.contains("rel") && t["rel"].is_number()) {
    out += fmt::format("{}rel {}%", out.empty() ? "" : ", ", formatSignificant(100.0 * t["rel"].get<double>(), 3));
  }
  if (t.contains("direction") && t["direction"].is_string()) {
    std::string d = t["direction"].get<std::string>();
    std::replace(d.begin(), d.end(), '_', ' ');
    out += (out.empty() ? "" : "; ") + d;
  }
  return out;
}

std::string limitText(const Json& row) {
  if (!row.contains("tolerance") || !row["tolerance"].is_object()) return "-";
  const Json& t = row["tolerance"];
  if (!t.contains("limit") || !t["limit"].is_number()) return "-";
  const std::string dir = t.value("direction", std::string());
  const std::string op = dir == "higher_is_better" ? ">= " : dir == "lower_is_better" ? "<= " : dir == "two_sided" ? "within " : "";
  return op + formatSignificant(t["limit"].get<double>(), 5);
}

// The rows of gate.json, regressions first (the order within one verdict kept).
std::vector<const Json*> sortedRows(const Json& gate, const std::string& file) {
  std::vector<const Json*> rows;
  for (const auto& r : gate["rows"]) {
    if (!r.is_object()) throw core::ConfigError(fmt::format("{}: every row must be an object", file));
    rows.push_back(&r);
  }
  std::stable_sort(rows.begin(), rows.end(),
                   [](const Json* a, const Json* b) { return rank(textOf(*a, "verdict")) < rank(textOf(*b, "verdict")); });
  return rows;
}

// The verdict badge, what was compared against what, and how many rows got each verdict.
void addVerdict(const Json& gate, const std::vector<const Json*>& rows, Section& s) {
  const bool pass = gate.value("pass", false);
  std::map<std::string, int> counts;
  for (const auto* r : rows) ++counts[textOf(*r, "verdict")];
  s.html += fmt::format(R"(<p><span class="badge big {}">{}</span></p>)", pass ? "pass" : "fail",
                        pass ? "GATE PASSED" : "GATE FAILED");
  s.html += fmt::format(R"(<p class="meta">current <b>{}</b> against baseline <b>{}</b>{}</p>)",
                        escapeXml(textOf(gate, "current")), escapeXml(textOf(gate, "baseline")),
                        gate.contains("gate_file") && gate["gate_file"].is_string()
                            ? " · tolerances from " + escapeXml(gate["gate_file"].get<std::string>())
                            : "");
  std::string summary;
  for (const char* v : {"regressed", "criteria_failed", "missing", "improved", "ok"}) {
    summary += fmt::format("{}{}: {}", summary.empty() ? "" : " · ", v, counts.count(v) > 0 ? counts[v] : 0);
  }
  s.html += fmt::format("<p>{} rows compared — {}</p>\n", rows.size(), escapeXml(summary));
  s.markdown += fmt::format("**{}** — current `{}` against baseline `{}`\n\n{} rows: {}\n\n", pass ? "GATE PASSED" : "GATE FAILED",
                            textOf(gate, "current"), textOf(gate, "baseline"), rows.size(), summary);
}

void addWarnings(const Json& gate, Section& s) {
  if (!gate.contains("warnings") || !gate["warnings"].is_array() || gate["warnings"].empty()) return;
  s.html += "<h2>Warnings</h2>\n<ul class=\"warnings\">";
  s.markdown += "Warnings:\n\n";
  for (const auto& w : gate["warnings"]) {
    const std::string text = w.is_string() ? w.get<std::string>() : w.dump();
    s.html += "<li>" + escapeXml(text) + "</li>";
    s.markdown += "- " + markdownCell(text) + "\n";
  }
  s.html += "</ul>\n";
  s.markdown += "\n";
}

// One table of the rows whose verdict rank is in [lo, hi]; nothing when there are none.
void addRowTable(const std::vector<const Json*>& rows, const std::string& title, const std::string& explain, int lo,
                 int hi, Section& s) {
  Table t;
  t.headers = {"case", "metric", "baseline", "current", "change", "allowed", "tolerance", "verdict", "details"};
  t.numeric = {false, false, true, true, true, true, false, false, false};
  t.cls = "gate";
  t.sortable = true;
  std::vector<std::vector<std::string>> md;
  for (const auto* r : rows) {
    const std::string verdict = textOf(*r, "verdict");
    const int k = rank(verdict);
    if (k < lo || k > hi) continue;
    std::string case_id = textOf(*r, "case");
    const std::string group = textOf(*r, "group");
    const std::string metric = textOf(*r, "metric");
    t.rows.push_back({{case_id, "", "", "", group.empty() ? "" : "group " + group},
                      {metric == "*" ? "(whole case)" : metric, "", "", "", metric == "*" ? "" : metricInfo(metric).description},
                      {numberText(*r, "baseline"), "", "", "", ""},
                      {numberText(*r, "current"), "", "", "", ""},
                      {deltaText(*r), "", "", r->contains("delta") && (*r)["delta"].is_number() ? formatSignificant((*r)["delta"].get<double>(), 12) : "", ""},
                      {limitText(*r), "", "", "", ""},
                      {toleranceText(*r), "", "", "", ""},
                      {verdict, "", "verdict", std::to_string(k), ""},
                      {textOf(*r, "message"), "", "", "", ""}});
    t.row_classes.push_back("v-" + verdict);
    md.push_back({case_id, metric, numberText(*r, "baseline"), numberText(*r, "current"), deltaText(*r), limitText(*r),
                  k <= 2 ? "**" + verdict + "**" : verdict});
  }
  if (t.rows.empty()) return;
  s.html += fmt::format("<h2>{} ({})</h2>\n<p>{}</p>\n", escapeXml(title), t.rows.size(), escapeXml(explain));
  s.html += renderHtmlTable(t);
  s.markdown += fmt::format("## {} ({})\n\n{}\n",
                            title, t.rows.size(),
                            markdownTable({"case", "metric", "baseline", "current", "change", "allowed", "verdict"}, md,
                                          {false, false, true, true, true, true, false}));
}

}  // namespace

Section gateSections(const Json& gate, const std::string& file, ReportContext& /*ctx*/) {
  if (!gate.is_object() || !gate.contains("rows") || !gate["rows"].is_array()) {
    throw core::ConfigError(fmt::format("{}: not a gate result (needs a \"rows\" array)", file));
  }
  Section s;
  const std::vector<const Json*> rows = sortedRows(gate, file);
  addVerdict(gate, rows, s);
  addWarnings(gate, s);
  addRowTable(rows, "Regressions, failed criteria and missing results",
              "These fail the gate: a metric moved beyond its tolerance in the bad direction, a case failed its own "
              "criteria, or a case or metric is in only one of the two folders.",
              0, 2, s);
  addRowTable(rows, "Improvements", "Metrics that moved beyond their tolerance in the good direction (consider a new baseline).",
              3, 3, s);
  addRowTable(rows, "Within tolerance", "Everything else that was compared.", 4, 4, s);
  if (rows.empty()) s.html += R"(<p class="note">gate.json has no rows: nothing was compared.</p>)";
  return s;
}

}  // namespace carbench::report
