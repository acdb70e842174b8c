#include "batch/junit.h"

#include <map>
#include <vector>

#include <fmt/format.h>

namespace carbench::batch {

std::string xmlEscape(std::string_view text, bool attribute) {
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += attribute ? "&quot;" : "\""; break;
      case '\'': out += attribute ? "&apos;" : "'"; break;
      case '\n': out += attribute ? "&#10;" : "\n"; break;
      case '\t': out += attribute ? "&#9;" : "\t"; break;
      case '\r': out += attribute ? "&#13;" : "\r"; break;
      default:
        out += (static_cast<unsigned char>(ch) < 0x20) ? '?' : ch;
    }
  }
  return out;
}

std::string junitXml(const GateReport& report) {
  // Groups in order of first appearance.
  std::vector<std::string> groups;
  std::map<std::string, std::vector<const GateRow*>> by_group;
  for (const auto& row : report.rows) {
    auto [it, inserted] = by_group.try_emplace(row.group);
    if (inserted) groups.push_back(row.group);
    it->second.push_back(&row);
  }
  if (groups.empty()) groups.push_back(report.name);  // an empty comparison is still a valid file
  auto failures = [](const std::vector<const GateRow*>& rows) {
    std::size_t n = 0;
    for (const GateRow* r : rows) n += (r->verdict == Verdict::kRegressed || r->verdict == Verdict::kCriteriaFailed) ? 1 : 0;
    return n;
  };
  auto errors = [](const std::vector<const GateRow*>& rows) {
    std::size_t n = 0;
    for (const GateRow* r : rows) n += r->verdict == Verdict::kMissing ? 1 : 0;
    return n;
  };
  std::vector<const GateRow*> all;
  for (const auto& row : report.rows) all.push_back(&row);

  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += fmt::format("<testsuites name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"{}\" time=\"0\">\n",
                   xmlEscape("carbench gate " + report.name), all.size(), failures(all), errors(all));
  for (const auto& g : groups) {
    const auto& rows = by_group[g];
    x += fmt::format("  <testsuite name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"{}\" skipped=\"0\" time=\"0\">\n",
                     xmlEscape(g), rows.size(), failures(rows), errors(rows));
    x += "    <properties>\n";
    x += fmt::format("      <property name=\"baseline\" value=\"{}\"/>\n", xmlEscape(report.baseline_path));
    x += fmt::format("      <property name=\"current\" value=\"{}\"/>\n", xmlEscape(report.current_path));
    x += "    </properties>\n";
    for (const GateRow* r : rows) {
      const std::string open = fmt::format("    <testcase classname=\"{}\" name=\"{}\" time=\"0\"", xmlEscape(r->group + "." + r->case_id),
                                           xmlEscape(r->metric));
      std::string body;
      if (r->verdict == Verdict::kRegressed || r->verdict == Verdict::kCriteriaFailed) {
        body = fmt::format("      <failure type=\"{}\" message=\"{}\">{}</failure>\n", verdictName(r->verdict), xmlEscape(r->message),
                           xmlEscape(fmt::format("baseline {}, current {}, limit {}", formatValue(r->baseline),
                                                 formatValue(r->current), r->tolerance ? formatValue(r->limit) : "-"),
                                     false));
      } else if (r->verdict == Verdict::kMissing) {
        body = fmt::format("      <error type=\"missing\" message=\"{}\"/>\n", xmlEscape(r->message));
      } else if (r->verdict == Verdict::kImproved) {
        body = fmt::format("      <system-out>{}</system-out>\n", xmlEscape(r->message, false));
      }
      x += body.empty() ? open + "/>\n" : open + ">\n" + body + "    </testcase>\n";
    }
    if (!report.warnings.empty()) {
      std::string text;
      for (const auto& w : report.warnings) text += "warning: " + w + "\n";
      x += "    <system-out>" + xmlEscape(text, false) + "</system-out>\n";
    }
    x += "  </testsuite>\n";
  }
  x += "</testsuites>\n";
  return x;
}

}  // namespace carbench::batch
