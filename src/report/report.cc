#include "report/report.h"

#include <filesystem>

#include <fmt/format.h>

#include "batch/results_folder.h"
#include "core/error.h"
#include "core/files.h"
#include "report/html.h"
#include "report/sections.h"
#include "report/svg_plot.h"
#include "scenario/results.h"

namespace carbench::report {

namespace fs = std::filesystem;
using core::Json;

namespace {

std::string footer(const std::string& dir) {
  return fmt::format(R"(<footer>Made by <code>carbench report {}</code> (carbench {}). Self-contained: the plots are inline SVG; nothing is loaded from the network.</footer>)",
                     escapeXml(dir), escapeXml(scenario::version()));
}

// The gate.json of a gate folder, or `p` itself when it is a gate.json; empty otherwise.
fs::path gateFileOf(const fs::path& p) {
  if (core::isFile(p) && p.filename() == "gate.json") return p;
  if (core::isFolder(p) && core::isFile(p / "gate.json")) return p / "gate.json";
  return {};
}

// The page is the section under an h1 of the report's title.
void setTitledBody(const Section& s, Report& rep, std::string& body) {
  body = fmt::format("<h1>{}</h1>\n{}", escapeXml(rep.title), s.html);
  rep.markdown = fmt::format("# {}\n\n{}", rep.title, s.markdown);
}

std::string titleOr(const ReportOptions& options, const std::string& fallback) {
  return options.title.empty() ? fallback : options.title;
}

// A run, suite or sweep folder.
void buildResultsPage(const std::string& dir, ReportContext& ctx, Report& rep, std::string& body) {
  const ReportOptions& options = ctx.options();
  const batch::ResultsFolder f = batch::loadResultsFolder(dir);
  rep.kind = f.kind;
  if (f.kind != "sweep" && !options.axes.empty()) ctx.warn("--axes applies to sweep folders only; ignored");
  if (f.kind == "run") {
    rep.title = titleOr(options, fmt::format("Run report: {}", f.name));
    const Section s = runSection(f.cases.front(), ctx, 1);
    // The run's own heading is the page's h1.
    body = s.html;
    rep.markdown = s.markdown;
  } else if (f.kind == "suite") {
    rep.title = titleOr(options, fmt::format("Suite report: {}", f.name));
    std::string toc;
    for (const auto& c : f.cases) {
      toc += fmt::format(R"(<a href="#run-{}">{}</a>)", escapeXml(slug(c.id)), escapeXml(c.id));
    }
    const Section s = suiteSections(f, ctx);
    body = fmt::format("<h1>{}</h1>\n<p class=\"meta\">{}{}</p>\n<nav class=\"toc\">{}</nav>\n{}", escapeXml(rep.title),
                       f.meta.contains("version") ? "carbench " + escapeXml(formatMetric(f.meta["version"])) + " · " : "",
                       escapeXml(f.path), toc, s.html);
    rep.markdown = fmt::format("# {}\n\n{}", rep.title, s.markdown);
  } else {
    rep.title = titleOr(options, fmt::format("Sweep report: {}", f.name));
    setTitledBody(sweepSections(f, ctx), rep, body);
  }
}

// What the report left out, at the end of the page and of the summary.
void addNotes(Report& rep, std::string& body) {
  if (rep.warnings.empty()) return;
  std::string list;
  for (const auto& w : rep.warnings) list += "<li>" + escapeXml(w) + "</li>";
  body += fmt::format("<h2>Report notes</h2>\n<ul class=\"notes\">{}</ul>\n", list);
  rep.markdown += "\nReport notes:\n\n";
  for (const auto& w : rep.warnings) rep.markdown += "- " + markdownCell(w) + "\n";
}

}  // namespace

Report buildReport(const std::string& dir, const ReportOptions& options) {
  ReportContext ctx(options);
  Report rep;
  std::string body;
  const fs::path p(dir);
  const fs::path gate_file = gateFileOf(p);
  if (core::isFolder(p) && core::isFile(p / "tune.json")) {
    // A tuning folder (carbench tune --out DIR).
    const Json tune = core::loadJsonFile((p / "tune.json").string());
    rep.kind = "tune";
    rep.title = titleOr(options, fmt::format("Tuning report: {}", p.filename().string()));
    setTitledBody(tuneSections(tune, (p / "tune.json").string(), ctx), rep, body);
  } else if (!gate_file.empty()) {
    const Json gate = core::loadJsonFile(gate_file.string());
    rep.kind = "gate";
    const std::string name = gate.is_object() ? gate.value("name", std::string()) : std::string();
    rep.title = titleOr(options, name.empty() ? "Regression gate" : "Regression gate: " + name);
    setTitledBody(gateSections(gate, gate_file.string(), ctx), rep, body);
  } else {
    buildResultsPage(dir, ctx, rep, body);
  }
  rep.warnings = ctx.warnings();
  addNotes(rep, body);
  body += footer(dir);
  rep.html = htmlDocument(rep.title, body);
  return rep;
}

std::string markdownPathFor(const std::string& html_path) {
  fs::path p(html_path);
  p.replace_extension(".md");
  return p.string();
}

ReportFiles writeReport(const std::string& dir, const ReportOptions& options, Report* report) {
  ReportFiles files;
  if (!core::pathExists(dir)) throw core::ConfigError(fmt::format("{}: no such folder", dir));
  if (options.out.empty()) {
    const fs::path base = core::isFile(dir) ? fs::path(dir).parent_path() : fs::path(dir);
    files.html = (base / "report.html").string();
  } else {
    files.html = options.out;
  }
  files.markdown = markdownPathFor(files.html);
  if (files.markdown == files.html) {
    throw core::ConfigError(fmt::format("{}: the report's file name must not end in .md (the Markdown summary goes there)", files.html));
  }
  const fs::path parent = fs::path(files.html).parent_path();
  if (!parent.empty() && !core::isFolder(parent)) {
    throw core::ConfigError(fmt::format("{}: folder {} does not exist", files.html, parent.string()));
  }
  Report rep = buildReport(dir, options);
  scenario::writeFileAtomic(files.html, rep.html);
  scenario::writeFileAtomic(files.markdown, rep.markdown);
  if (report != nullptr) *report = std::move(rep);
  return files;
}

}  // namespace carbench::report
