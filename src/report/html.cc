#include "report/html.h"

#include <cctype>
#include <map>

#include <fmt/format.h>

#include "report/svg_plot.h"

namespace carbench::report {

MetricInfo metricInfo(const std::string& metric) {
  static const std::map<std::string, MetricInfo> kInfo = {
      {"lateral_rms_m", {"m", "RMS distance of the true position from the path (signed, by projection onto the nearest segment)", false}},
      {"lateral_max_m", {"m", "largest distance of the true position from the path", false}},
      {"lateral_rms_est_m", {"m", "RMS distance of the estimated position from the path (what the stack believes)", false}},
      {"yaw_rms_rad", {"rad", "RMS angle between the true heading and the path heading", false}},
      {"yaw_max_rad", {"rad", "largest angle between the true heading and the path heading", false}},
      {"cmd_jitter_std_rad_s", {"rad/s", "std of the commanded yaw rate, path included (the field calls below 0.15 healthy)", false}},
      {"cmd_jitter_excess_rad_s", {"rad/s", "std of commanded yaw rate minus v * curvature: what the controller adds (shipped criteria: <= 0.15)", false}},
      {"cmd_rate_rms_rad_s2", {"rad/s^2", "RMS rate of change of the commanded yaw rate", false}},
      {"est_position_rms_m", {"m", "RMS distance between estimated and true position", false}},
      {"est_yaw_rms_rad", {"rad", "RMS difference between estimated and true yaw", false}},
      {"est_yaw_final_rad", {"rad", "yaw estimation error at the end of the run", false}},
      {"completed", {"", "1 when the car reached the end of the path, else 0", true}},
      {"duration_s", {"s", "length of the tracked part of the run", false}},
      {"progress_m", {"m", "distance travelled along the path", true}},
      {"collisions", {"count", "contacts with anything but the floor", false}},
      {"saturation_fraction", {"", "fraction of the time a motor was at its torque limit", false}},
      {"cmd_dropped_fraction", {"", "fraction of commands the driver queue dropped", false}},
      {"cmd_age_mean_s", {"s", "mean age of the commands the driver applied", false}},
  };
  auto it = kInfo.find(metric);
  if (it != kInfo.end()) return it->second;
  // Unknown metrics: guess the unit from the name's suffix.
  auto ends = [&](const char* s) { return metric.size() >= std::char_traits<char>::length(s) && metric.ends_with(s); };
  MetricInfo info;
  info.unit = ends("_rad_s2") ? "rad/s^2" : ends("_rad_s") ? "rad/s" : ends("_rad") ? "rad" : ends("_m") ? "m"
            : ends("_s") ? "s" : "";
  return info;
}

std::string renderHtmlTable(const Table& t) {
  std::string cls = t.cls;
  if (t.sortable) cls += cls.empty() ? "sortable" : " sortable";
  // Wide tables scroll inside their own box instead of widening the page.
  std::string out = fmt::format(R"(<div class="table-wrap"><table{}>)", cls.empty() ? "" : fmt::format(R"( class="{}")", escapeXml(cls)));
  if (!t.caption.empty()) out += fmt::format("<caption>{}</caption>", escapeXml(t.caption));
  out += "<thead><tr>";
  for (std::size_t i = 0; i < t.headers.size(); ++i) {
    const bool num = i < t.numeric.size() && t.numeric[i];
    const std::string tip = i < t.header_titles.size() && !t.header_titles[i].empty()
                                ? fmt::format(R"( title="{}")", escapeXml(t.header_titles[i]))
                                : "";
    out += fmt::format("<th{}{}>{}</th>", num ? R"( class="num")" : "", tip, escapeXml(t.headers[i]));
  }
  out += "</tr></thead><tbody>";
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    std::string attrs;
    if (r < t.row_ids.size() && !t.row_ids[r].empty()) attrs += fmt::format(R"( id="{}")", escapeXml(t.row_ids[r]));
    if (r < t.row_classes.size() && !t.row_classes[r].empty()) attrs += fmt::format(R"( class="{}")", escapeXml(t.row_classes[r]));
    out += fmt::format("<tr{}>", attrs);
    for (std::size_t i = 0; i < t.rows[r].size(); ++i) {
      const Cell& c = t.rows[r][i];
      std::string ccls = c.cls;
      if (i < t.numeric.size() && t.numeric[i]) ccls += ccls.empty() ? "num" : " num";
      std::string a;
      if (!ccls.empty()) a += fmt::format(R"( class="{}")", escapeXml(ccls));
      if (!c.sort.empty()) a += fmt::format(R"( data-sort="{}")", escapeXml(c.sort));
      if (!c.title.empty()) a += fmt::format(R"( title="{}")", escapeXml(c.title));
      out += fmt::format("<td{}>{}</td>", a, c.html.empty() ? escapeXml(c.text) : c.html);
    }
    out += "</tr>";
  }
  return out + "</tbody></table></div>\n";
}

std::vector<Cell> textCells(const std::vector<std::string>& texts) {
  std::vector<Cell> cells;
  for (const auto& t : texts) cells.push_back({t, "", "", "", ""});
  return cells;
}

std::string joinList(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : separator) + item;
  return out;
}

std::string markdownCell(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n' || c == '\r') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

std::string markdownTable(const std::vector<std::string>& headers, const std::vector<std::vector<std::string>>& rows,
                          const std::vector<bool>& numeric) {
  std::string out = "|";
  for (const auto& h : headers) out.append(" ").append(markdownCell(h)).append(" |");
  out += "\n|";
  for (std::size_t i = 0; i < headers.size(); ++i) out += i < numeric.size() && numeric[i] ? "---:|" : "---|";
  out += "\n";
  for (const auto& row : rows) {
    out += "|";
    for (const auto& c : row) out.append(" ").append(markdownCell(c)).append(" |");
    out += "\n";
  }
  return out;
}

std::string slug(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (std::isalnum(c) != 0) {
      out += static_cast<char>(std::tolower(c));
    } else if (!out.empty() && out.back() != '-') {
      out += '-';
    }
  }
  while (!out.empty() && out.back() == '-') out.pop_back();
  return out.empty() ? "x" : out;
}

std::string badge(bool pass, const std::string& pass_text, const std::string& fail_text) {
  return pass ? fmt::format(R"(<span class="badge pass">{}</span>)", escapeXml(pass_text))
              : fmt::format(R"(<span class="badge fail">{}</span>)", escapeXml(fail_text));
}

namespace {

constexpr const char* kCss = R"css(
:root { color-scheme: light; }
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; color: #222; background: #f4f4f2; margin: 0; }
main { max-width: 1100px; margin: 0 auto; padding: 16px 24px 48px; background: #ffffff; }
h1 { font-size: 24px; margin: 8px 0 4px; }
h2 { font-size: 20px; margin: 28px 0 8px; border-bottom: 2px solid #ddd; padding-bottom: 4px; }
h3 { font-size: 16px; margin: 20px 0 6px; }
p, li { font-size: 14px; line-height: 1.45; }
.meta { color: #555; font-size: 13px; }
.note { background: #fff7e0; border-left: 4px solid #e0a800; padding: 6px 10px; font-size: 13px; }
.error { background: #fdecea; border-left: 4px solid #c62828; padding: 6px 10px; font-size: 13px; }
figure { margin: 12px 0 18px; }
figure svg { display: block; max-width: 100%; height: auto; border: 1px solid #e4e4e4; }
figcaption { font-size: 12px; color: #555; margin-top: 4px; }
.table-wrap { overflow-x: auto; max-width: 100%; margin: 8px 0 16px; }
table { border-collapse: collapse; font-size: 13px; }
caption { text-align: left; font-weight: bold; padding: 4px 0; }
th, td { border: 1px solid #d8d8d8; padding: 4px 8px; text-align: left; vertical-align: top; }
th { background: #eef0f3; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; }
td.num { white-space: nowrap; }
tbody tr:nth-child(even) { background: #fafafa; }
table.sortable th { cursor: pointer; }
.badge { display: inline-block; padding: 1px 8px; border-radius: 4px; font-weight: bold; font-size: 13px; color: #fff; }
.badge.pass { background: #2e7d32; }
.badge.fail { background: #c62828; }
.badge.big { font-size: 18px; padding: 3px 12px; }
td.pass { color: #1b5e20; font-weight: bold; }
td.fail { color: #b71c1c; font-weight: bold; }
tr.v-regressed td, tr.v-criteria_failed td { background: #fdecea; }
tr.v-missing td { background: #fff4e0; }
tr.v-improved td { background: #e8f5e9; }
td.verdict { font-weight: bold; }
nav.toc { font-size: 13px; }
nav.toc a { margin-right: 12px; }
.grid2 { display: flex; flex-wrap: wrap; gap: 0 12px; align-items: flex-start; }
.grid2 figure { margin: 6px 0; }
footer { color: #777; font-size: 12px; margin-top: 32px; }
)css";

// Optional: click a header of a table.sortable to re-sort it. The tables are already sorted
// in a useful order, so the page reads the same without JavaScript.
constexpr const char* kSortScript = R"js(
document.querySelectorAll('table.sortable').forEach(function (table) {
  table.querySelectorAll('th').forEach(function (th, col) {
    th.addEventListener('click', function () {
      var body = table.tBodies[0];
      var rows = Array.prototype.slice.call(body.rows);
      var asc = th.getAttribute('data-dir') !== 'asc';
      table.querySelectorAll('th').forEach(function (h) { h.removeAttribute('data-dir'); });
      th.setAttribute('data-dir', asc ? 'asc' : 'desc');
      function key(row) {
        var cell = row.cells[col];
        if (!cell) return '';
        var s = cell.getAttribute('data-sort');
        return s !== null ? s : cell.textContent;
      }
      rows.sort(function (a, b) {
        var x = key(a), y = key(b), nx = parseFloat(x), ny = parseFloat(y);
        var r = (!isNaN(nx) && !isNaN(ny)) ? nx - ny : x.localeCompare(y);
        return asc ? r : -r;
      });
      rows.forEach(function (row) { body.appendChild(row); });
    });
  });
});
)js";

}  // namespace

std::string htmlDocument(const std::string& title, const std::string& body) {
  return fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<meta name=\"generator\" content=\"carbench report\">\n<title>{}</title>\n<style>{}</style>\n</head>\n"
      "<body>\n<main>\n{}\n</main>\n<script>{}</script>\n</body>\n</html>\n",
      escapeXml(title), kCss, body, kSortScript);
}

}  // namespace carbench::report
