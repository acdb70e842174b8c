// A real browser renders the reports: headless Chromium takes a screenshot (its PNG size is
// checked from the IHDR chunk and its file size against a blank page rendered the same way),
// dumps the DOM after rendering (the SVG plots are there), and reports no console errors.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "report/report.h"
#include "report/report_fixture.h"

namespace carbench::report {
namespace {

namespace fs = std::filesystem;
using testing::count;

std::string findChromium() {
  const char* path = std::getenv("PATH");
  std::string dirs = path != nullptr ? path : "/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = dirs.find(':', start);
    const std::string dir = dirs.substr(start, end == std::string::npos ? std::string::npos : end - start);
    for (const char* name : {"chromium", "chromium-browser"}) {
      const fs::path p = fs::path(dir.empty() ? "." : dir) / name;
      std::error_code ec;
      if (fs::is_regular_file(p, ec) && access(p.c_str(), X_OK) == 0) return p.string();
    }
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return "";
}

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Runs Chromium headless on `html` with `mode` ("--screenshot=FILE" or "--dump-dom"); stdout
// and stderr go to the given files. Returns the exit status.
int runChromium(const std::string& chromium, const fs::path& html, const std::string& mode, const fs::path& out,
                const fs::path& err, const fs::path& profile) {
  fs::remove_all(profile);
  fs::create_directories(profile);
  const std::string cmd = fmt::format(
      "timeout 60 {} --headless --no-sandbox --disable-gpu --disable-background-networking --no-first-run "
      "--disable-component-update --disable-sync --user-data-dir={} --window-size=1200,2000 "
      "--enable-logging=stderr --v=0 {} {} >{} 2>{}",
      quote(chromium), quote(profile.string()), mode, quote("file://" + fs::absolute(html).string()), quote(out.string()),
      quote(err.string()));
  return std::system(cmd.c_str());
}

struct PngSize {
  std::uint32_t width = 0, height = 0;
};

// The PNG signature, then the IHDR chunk: length (13), "IHDR", width, height (big-endian).
PngSize pngSize(const fs::path& file) {
  const std::string bytes = testing::readFile(file);
  if (bytes.size() < 24) return {};
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  for (int i = 0; i < 8; ++i) {
    if (static_cast<unsigned char>(bytes[i]) != kSig[i]) return {};
  }
  if (bytes.substr(12, 4) != "IHDR") return {};
  auto be32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  return {be32(16), be32(20)};
}

// Lines of a Chromium log that report a page error. Chromium logs every console message as
// "...:CONSOLE(line)] ..." (console.error too, at INFO level); the report pages never write to
// the console, so any such line is a problem.
std::string consoleErrors(const fs::path& log) {
  std::ifstream in(log);
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.find("Uncaught") != std::string::npos || line.find("ERROR:CONSOLE") != std::string::npos ||
        line.find(":CONSOLE") != std::string::npos) {
      out += line + "\n";
    }
  }
  return out;
}

void checkRendered(const std::string& chromium, const fs::path& html, const fs::path& work, const std::string& tag,
                   std::uintmax_t blank_png_bytes, std::size_t min_svgs) {
  const fs::path png = work / (tag + ".png");
  ASSERT_EQ(runChromium(chromium, html, "--screenshot=" + png.string(), work / (tag + ".out"), work / (tag + ".log"),
                        work / (tag + "-profile")),
            0)
      << testing::readFile(work / (tag + ".log"));
  ASSERT_TRUE(fs::is_regular_file(png)) << testing::readFile(work / (tag + ".log"));
  const PngSize size = pngSize(png);
  EXPECT_EQ(size.width, 1200u);
  EXPECT_EQ(size.height, 2000u);
  // A page with plots compresses far worse than a blank one.
  EXPECT_GT(fs::file_size(png), 4 * blank_png_bytes) << "the page looks blank: " << fs::file_size(png) << " bytes vs "
                                                     << blank_png_bytes << " for a blank page";
  EXPECT_EQ(consoleErrors(work / (tag + ".log")), "");

  const fs::path dom = work / (tag + ".dom.html");
  ASSERT_EQ(runChromium(chromium, html, "--dump-dom", dom, work / (tag + ".dom.log"), work / (tag + "-profile")), 0);
  const std::string text = testing::readFile(dom);
  EXPECT_GE(count(text, "<svg "), min_svgs) << "the rendered DOM keeps the inline SVG plots";
  EXPECT_GE(count(text, "<polyline ") + count(text, "class=\"cell\""), min_svgs);
  EXPECT_NE(text.find("</table>"), std::string::npos);
  EXPECT_EQ(consoleErrors(work / (tag + ".dom.log")), "");
}

TEST(Browser, ChromiumRendersTheRunAndSweepReports) {
  const std::string chromium = findChromium();
  if (chromium.empty()) {
    GTEST_SKIP() << "chromium is not installed (scripts/install-deps.sh installs Debian's chromium package): "
                    "the real-browser check of the report pages is skipped";
  }
  const fs::path work = testing::freshDir("browser");

  // A blank page, rendered the same way, for the file-size comparison.
  testing::writeFile(work / "blank.html", "<!DOCTYPE html><html><head><meta charset=\"utf-8\"></head><body></body></html>\n");
  const fs::path blank = work / "blank.png";
  ASSERT_EQ(runChromium(chromium, work / "blank.html", "--screenshot=" + blank.string(), work / "blank.out",
                        work / "blank.log", work / "blank-profile"),
            0)
      << testing::readFile(work / "blank.log");
  ASSERT_TRUE(fs::is_regular_file(blank));
  EXPECT_EQ(pngSize(blank).width, 1200u);

  // The console check itself works: a page with a script error is caught.
  testing::writeFile(work / "broken.html", "<!DOCTYPE html><html><body><p>x</p><script>no_such_thing.call();</script></body></html>\n");
  ASSERT_EQ(runChromium(chromium, work / "broken.html", "--dump-dom", work / "broken.dom", work / "broken.log",
                        work / "broken-profile"),
            0);
  EXPECT_NE(consoleErrors(work / "broken.log").find("Uncaught"), std::string::npos)
      << "Chromium did not log the page's script error; the console checks below would prove nothing:\n"
      << testing::readFile(work / "broken.log");

  ReportOptions o;
  o.out = (work / "run.html").string();
  writeReport(testing::runFolder().string(), o);
  checkRendered(chromium, work / "run.html", work, "run", fs::file_size(blank), 5);

  // A sweep page exercises the sortable tables' script.
  const fs::path sweep = testing::freshDir("browser_sweep");
  testing::writeFile(sweep / "sweep.json", R"({"sweep": "s", "axes": [{"key": "a", "kind": "grid", "values": [1, 2]},
                                               {"key": "b", "kind": "grid", "values": ["x", "y"]}]})");
  std::string lines;
  for (int a : {1, 2}) {
    for (const char* b : {"x", "y"}) {
      lines += fmt::format(R"({{"id": "c{}{}", "params": {{"a": {}, "b": "{}"}}, "seed": 1, "result": {{"scenario": "t", "status": "ok", "metrics": {{"lateral_rms_m": {}}}, "pass": true}}}})",
                           a, b, a, b, 0.01 * a + (b[0] == 'x' ? 0.0 : 0.005)) + "\n";
    }
  }
  testing::writeFile(sweep / "cases.jsonl", lines);
  o.out = (work / "sweep.html").string();
  writeReport(sweep.string(), o);
  checkRendered(chromium, work / "sweep.html", work, "sweep", fs::file_size(blank), 1);
}

// Measures the rendered page in the browser (layout is Chromium's, not the report's estimate):
// every heat-map column label whole (its text is a category, never cut with "…"), inside its
// <svg> (an <svg> clips what lies outside it), below the cells and above the axis name; every
// tick of the tune plot's evaluation axis a whole number. Writes one line per finding into
// <pre id="carbench-check">: "ok heat-labels N", "ok tune-ticks N" or "FAIL ...".
const char* const kMeasureScript = R"js(
<pre id="carbench-check"></pre><script>
(function () {
  const out = [];
  let labels = 0, ticks = 0;
  for (const svg of document.querySelectorAll('svg.heatmap')) {
    const box = svg.getBoundingClientRect();
    let cellsBottom = -1e9;
    for (const c of svg.querySelectorAll('rect.cell')) cellsBottom = Math.max(cellsBottom, c.getBoundingClientRect().bottom);
    const axis = svg.querySelector('g.axis.x');
    let lowest = -1e9;
    for (const t of axis.querySelectorAll('text.tick')) {
      const r = t.getBoundingClientRect();
      lowest = Math.max(lowest, r.bottom);
      const text = t.textContent;
      if (text.endsWith('…')) out.push('FAIL cut label ' + text);
      if (r.left < box.left - 0.5 || r.right > box.right + 0.5 || r.bottom > box.bottom + 0.5) out.push('FAIL label outside its svg: ' + text);
      if (r.top < cellsBottom - 1) out.push('FAIL label over the cells: ' + text);
      ++labels;
    }
    const name = axis.querySelector('text.label').getBoundingClientRect();
    if (name.top < lowest - 1) out.push('FAIL the axis name overlaps the labels in ' + svg.id);
  }
  for (const svg of document.querySelectorAll('svg.plot')) {
    if (!svg.querySelector('title') || svg.querySelector('title').textContent !== 'Objective over the search') continue;
    for (const t of svg.querySelectorAll('g.axis.x text.tick')) {
      if (!/^-?[0-9]+$/.test(t.textContent)) out.push('FAIL evaluation tick ' + t.textContent);
      ++ticks;
    }
  }
  out.push('ok heat-labels ' + labels, 'ok tune-ticks ' + ticks);
  document.getElementById('carbench-check').textContent = out.join('\n');
})();
</script>)js";

// The lines the measuring script wrote, from a --dump-dom of `html` with the script appended.
std::string measure(const std::string& chromium, const fs::path& html, const fs::path& work, const std::string& tag) {
  std::string page = testing::readFile(html);
  const auto body = page.rfind("</body>");
  page.insert(body == std::string::npos ? page.size() : body, kMeasureScript);
  const fs::path probe = work / (tag + "-measured.html");
  testing::writeFile(probe, page);
  const fs::path dom = work / (tag + "-measured.dom");
  EXPECT_EQ(runChromium(chromium, probe, "--dump-dom", dom, work / (tag + "-measured.log"), work / (tag + "-profile")), 0);
  const std::string text = testing::readFile(dom);
  const std::string open = "<pre id=\"carbench-check\">";
  const auto a = text.find(open);
  if (a == std::string::npos) return "no measurement (the script did not run)";
  const auto b = text.find("</pre>", a);
  return text.substr(a + open.size(), b - a - open.size());
}

// In the browser: the league's long controller names are whole under the heat maps and inside
// them; the tune report's evaluation axis has whole-number ticks.
TEST(Browser, LabelsFitAndEvaluationTicksAreWhole) {
  const std::string chromium = findChromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium is not installed: the real-browser check of the labels is skipped";
  const fs::path work = testing::freshDir("browser_labels");
  const fs::path league = testing::freshDir("browser_league");
  const std::vector<std::string> ctl = {"pure_pursuit", "regulated_pure_pursuit", "stanley", "pid", "sliding_mode", "mpc"};
  testing::writeFile(league / "sweep.json", fmt::format(R"({{"sweep": "league", "base_kind": "suite",
      "axes": [{{"key": "controller.type", "kind": "grid", "values": ["{}"]}}]}})", fmt::join(ctl, "\", \"")));
  std::string lines;
  for (const char* sc : {"standard_track", "figure_eight_fast", "delay_stress"}) {
    for (std::size_t c = 0; c < ctl.size(); ++c) {
      lines += fmt::format(R"({{"id": "{0}_{1}", "params": {{"controller.type": "{1}"}}, "seed": 1, "result": {{"scenario": "{0}", "status": "ok", "metrics": {{"lateral_rms_m": {2}}}, "pass": true}}}})",
                           sc, ctl[c], 0.01 + 0.004 * static_cast<double>(c) + (sc[0] == 'f' ? 0.05 : 0.0)) + "\n";
    }
  }
  testing::writeFile(league / "cases.jsonl", lines);
  ReportOptions o;
  o.out = (work / "league.html").string();
  writeReport(league.string(), o);
  const std::string league_check = measure(chromium, work / "league.html", work, "league");
  EXPECT_EQ(league_check.find("FAIL"), std::string::npos) << league_check;
  EXPECT_NE(league_check.find("ok heat-labels 6"), std::string::npos) << league_check;

  const fs::path tune = testing::freshDir("browser_tune");
  std::string evals;
  for (int i = 0; i < 7; ++i) {
    evals += fmt::format(R"({}{{"index": {}, "params": {{"controller.lookahead_gain": {}}}, "objective": {}, "lateral_rms_m": 0.04, "cmd_jitter_std_rad_s": 0.1, "failed_criteria": 0, "failed_runs": 0}})",
                         i > 0 ? ", " : "", i, 0.3 + 0.05 * i, 0.05 - 0.001 * i);
  }
  testing::writeFile(tune / "tune.json", fmt::format(R"({{"params": [{{"key": "controller.lookahead_gain", "lo": 0.1, "hi": 1.0, "start": 0.3, "unit": ""}}],
      "evaluations": [{0}], "best": {{"index": 6, "objective": 0.044, "params": {{"controller.lookahead_gain": 0.6}}}}, "start": {{"index": 0, "objective": 0.05}},
      "cases": ["standard_track"], "stop_reason": "budget"}})", evals));
  o.out = (work / "tune.html").string();
  writeReport(tune.string(), o);
  const std::string tune_check = measure(chromium, work / "tune.html", work, "tune");
  EXPECT_EQ(tune_check.find("FAIL"), std::string::npos) << tune_check;
  EXPECT_EQ(tune_check.find("ok tune-ticks 0"), std::string::npos) << "no evaluation ticks found: " << tune_check;
}

}  // namespace
}  // namespace carbench::report
