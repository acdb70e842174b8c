// The pieces every report page is built from: the page skeleton (inline CSS, an optional
// table-sorting script the page does not need to be read), tables in HTML and Markdown, and
// what each metric means.
#pragma once

#include <string>
#include <vector>

namespace carbench::report {

// What a metric is, for table columns and plot titles.
struct MetricInfo {
  std::string unit;         // "m", "rad", "rad/s", "" (dimensionless), "count"
  std::string description;  // one short sentence
  bool higher_is_better = false;
};
MetricInfo metricInfo(const std::string& metric);

// A table cell: `text` is escaped; `html` (if set) is inserted as is. `sort` is the key the
// optional script sorts by (a number for numeric columns).
struct Cell {
  std::string text;
  std::string html;
  std::string cls;
  std::string sort;
  std::string title;  // tooltip
};

struct Table {
  std::vector<std::string> headers;
  std::vector<std::string> header_titles;  // tooltips, optional
  std::vector<bool> numeric;               // right-aligned columns, optional
  std::vector<std::vector<Cell>> rows;
  std::vector<std::string> row_classes;    // optional, per row
  std::vector<std::string> row_ids;        // optional, per row
  bool sortable = false;                   // click a header to re-sort (needs JavaScript)
  std::string cls;
  std::string caption;
};

std::string renderHtmlTable(const Table& table);
// A table row of plain text cells (no markup, class, sort key or tooltip).
std::vector<Cell> textCells(const std::vector<std::string>& texts);

// The items joined by `separator`, skipping the separator while the text so far is empty.
std::string joinList(const std::vector<std::string>& items, const std::string& separator = ", ");

// Escapes | and line breaks for a Markdown table cell.
std::string markdownCell(const std::string& text);
// A GitHub-flavoured Markdown table; `numeric` columns are right-aligned.
std::string markdownTable(const std::vector<std::string>& headers, const std::vector<std::vector<std::string>>& rows,
                          const std::vector<bool>& numeric = {});

// An id fragment from any text: lowercase letters, digits and '-'.
std::string slug(const std::string& text);

// A whole HTML document around `body` (already HTML).
std::string htmlDocument(const std::string& title, const std::string& body);

// "PASS" / "FAIL" badge.
std::string badge(bool pass, const std::string& pass_text = "PASS", const std::string& fail_text = "FAIL");

}  // namespace carbench::report
