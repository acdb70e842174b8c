#include "batch/bench_report.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <fmt/format.h>

#include "core/error.h"
#include "core/files.h"
#include "core/process.h"
#include "scenario/results.h"

namespace carbench::batch {

namespace fs = std::filesystem;
using core::Json;

namespace {

// Fields of a Google Benchmark entry that are not user counters.
const std::set<std::string>& standardFields() {
  static const std::set<std::string> f = {
      "name", "family_index", "per_family_instance_index", "run_name", "run_type", "repetitions",
      "repetition_index", "threads", "iterations", "real_time", "cpu_time", "time_unit", "items_per_second",
      "bytes_per_second", "label", "aggregate_name", "aggregate_unit", "error_occurred", "error_message",
      "program", "ratio", "ratio_basis", "big_o", "rms"};
  return f;
}

double toNanoseconds(double t, const std::string& unit) {
  if (unit == "us") return t * 1e3;
  if (unit == "ms") return t * 1e6;
  if (unit == "s") return t * 1e9;
  return t;  // "ns"
}

double number(const Json& j, const char* key) {
  auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : std::nan("");
}

std::string str(const Json& j, const char* key) {
  auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

std::string siRate(double v) {
  if (!std::isfinite(v)) return "-";
  const char* suffix = "";
  for (const char* s : {"k", "M", "G", "T"}) {
    if (std::abs(v) < 1000.0) break;
    v /= 1000.0;
    suffix = s;
  }
  return fmt::format("{:.4g}{}/s", v, suffix);
}

std::string timeText(const Json& e, const char* key) {
  const double t = number(e, key);
  if (!std::isfinite(t)) return "-";
  const std::string unit = str(e, "time_unit");
  const std::string u = unit.empty() ? "ns" : unit;
  return t >= 1000.0 ? fmt::format("{:.0f} {}", t, u) : fmt::format("{:.4g} {}", t, u);
}

std::string countersText(const Json& e) {
  std::string out;
  for (const auto& [k, v] : benchCounters(e)) out += fmt::format("{}{}={:.4g}", out.empty() ? "" : ", ", k, v);
  const std::string label = str(e, "label");
  if (!label.empty()) out += (out.empty() ? "" : ", ") + std::string("label=") + label;
  if (e.value("error_occurred", false)) out += (out.empty() ? "" : ", ") + std::string("error: ") + str(e, "error_message");
  return out.empty() ? "-" : out;
}

std::string ratioText(const Json& e) {
  const double r = number(e, "ratio");
  if (!std::isfinite(r)) return "-";
  return fmt::format("{:.3f}x", r);
}

std::string htmlEscape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += ch;
    }
  }
  return out;
}

// Benchmarks grouped by program, programs in the order they ran.
std::vector<std::pair<std::string, std::vector<const Json*>>> byProgram(const Json& merged) {
  std::vector<std::pair<std::string, std::vector<const Json*>>> out;
  if (!merged.contains("benchmarks")) return out;
  for (const auto& e : merged["benchmarks"]) {
    const std::string p = str(e, "program");
    auto it = std::find_if(out.begin(), out.end(), [&](const auto& x) { return x.first == p; });
    if (it == out.end()) {
      out.push_back({p, {}});
      it = out.end() - 1;
    }
    it->second.push_back(&e);
  }
  return out;
}

bool hasCompare(const Json& merged) { return merged.contains("compare") && merged["compare"].is_object(); }

}  // namespace

std::vector<std::pair<std::string, double>> benchCounters(const Json& entry) {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& [k, v] : entry.items()) {
    if (standardFields().count(k) == 0 && v.is_number()) out.push_back({k, v.get<double>()});
  }
  return out;
}

std::string defaultBenchDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "bench";
  return (exe.parent_path() / ".." / ".." / "bench").lexically_normal().string();
}

std::vector<std::string> benchPrograms(const std::string& bench_dir) {
  return {(fs::path(bench_dir) / "bench_sim").string(), (fs::path(bench_dir) / "bench_scenario").string()};
}

Json mergeBenchmarks(const std::vector<std::pair<std::string, Json>>& runs) {
  Json merged{{"carbench_version", scenario::version()}, {"carbench_commit", scenario::commitId()}, {"programs", Json::array()}, {"benchmarks", Json::array()}};
  for (const auto& [program, j] : runs) {
    if (!j.is_object() || !j.contains("benchmarks") || !j["benchmarks"].is_array()) {
      throw core::ConfigError(fmt::format("{}: not Google Benchmark JSON output (no \"benchmarks\" array)", program));
    }
    merged["programs"].push_back({{"name", program}, {"context", j.value("context", Json::object())}});
    for (Json e : j["benchmarks"]) {
      if (!e.is_object() || !e.contains("name")) {
        throw core::ConfigError(fmt::format("{}: a benchmark entry without a name", program));
      }
      e["program"] = program;
      merged["benchmarks"].push_back(std::move(e));
    }
  }
  return merged;
}

void compareBenchmarks(Json& merged, const Json& old, const std::string& old_path) {
  if (!old.is_object() || !old.contains("benchmarks") || !old["benchmarks"].is_array()) {
    throw core::ConfigError(fmt::format("{}: not a bench.json or Google Benchmark JSON file (no \"benchmarks\" array)", old_path));
  }
  // Match by program and name; an old file without programs (plain Google Benchmark output)
  // matches by name alone.
  std::map<std::string, const Json*> by_key, by_name;
  for (const auto& e : old["benchmarks"]) {
    if (!e.is_object() || !e.contains("name") || !e["name"].is_string()) {
      throw core::ConfigError(fmt::format("{}: a benchmark entry without a name", old_path));
    }
    by_key[str(e, "program") + "\n" + str(e, "name")] = &e;
    by_name[str(e, "name")] = &e;
  }
  std::set<std::string> used;
  Json only_new = Json::array();
  std::size_t matched = 0;
  for (auto& e : merged["benchmarks"]) {
    const std::string key = str(e, "program") + "\n" + str(e, "name");
    const Json* o = nullptr;
    if (auto it = by_key.find(key); it != by_key.end()) {
      o = it->second;
    } else if (auto jt = by_name.find(str(e, "name")); jt != by_name.end() && str(*jt->second, "program").empty()) {
      o = jt->second;
    }
    if (o == nullptr) {
      only_new.push_back(str(e, "name"));
      continue;
    }
    used.insert(str(*o, "program") + "\n" + str(*o, "name"));
    const double ni = number(e, "items_per_second"), oi = number(*o, "items_per_second");
    const double nt = toNanoseconds(number(e, "cpu_time"), str(e, "time_unit"));
    const double ot = toNanoseconds(number(*o, "cpu_time"), str(*o, "time_unit"));
    if (std::isfinite(ni) && std::isfinite(oi) && ni > 0 && oi > 0) {
      e["ratio"] = ni / oi;
      e["ratio_basis"] = "items_per_second";
    } else if (std::isfinite(nt) && std::isfinite(ot) && nt > 0 && ot > 0) {
      e["ratio"] = ot / nt;
      e["ratio_basis"] = "cpu_time";
    } else {
      continue;
    }
    ++matched;
  }
  Json only_old = Json::array();
  for (const auto& e : old["benchmarks"]) {
    if (used.count(str(e, "program") + "\n" + str(e, "name")) == 0) only_old.push_back(str(e, "name"));
  }
  merged["compare"] = {{"against", old_path}, {"matched", matched}, {"only_new", only_new}, {"only_old", only_old}};
}

std::string benchMarkdown(const Json& merged) {
  const bool cmp = hasCompare(merged);
  std::string md = fmt::format("# carbench bench ({})\n\n", str(merged, "carbench_version"));
  if (cmp) {
    md += fmt::format("Ratios against `{}`: new/old items per second, or old/new CPU time; above 1 is faster.\n\n",
                      str(merged["compare"], "against"));
  }
  for (const auto& [program, entries] : byProgram(merged)) {
    md += fmt::format("## {}\n\n", program.empty() ? "benchmarks" : program);
    md += cmp ? "| name | time | cpu | iterations | items/s | counters | ratio |\n|---|---:|---:|---:|---:|---|---:|\n"
              : "| name | time | cpu | iterations | items/s | counters |\n|---|---:|---:|---:|---:|---|\n";
    for (const Json* e : entries) {
      md += fmt::format("| {} | {} | {} | {} | {} | {} |", str(*e, "name"), timeText(*e, "real_time"), timeText(*e, "cpu_time"),
                        e->value("iterations", std::int64_t{0}), siRate(number(*e, "items_per_second")), countersText(*e));
      if (cmp) md += fmt::format(" {} |", ratioText(*e));
      md += "\n";
    }
    md += "\n";
  }
  if (cmp) {
    const Json& c = merged["compare"];
    if (!c["only_new"].empty()) md += fmt::format("New (no ratio): {}\n\n", c["only_new"].dump());
    if (!c["only_old"].empty()) md += fmt::format("Only in the old run: {}\n\n", c["only_old"].dump());
  }
  return md;
}

std::string benchHtml(const Json& merged) {
  const bool cmp = hasCompare(merged);
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>carbench bench</title>\n<style>\n"
      "body{font-family:system-ui,sans-serif;margin:2em;color:#222}table{border-collapse:collapse;margin-bottom:2em}\n"
      "th,td{border:1px solid #ccc;padding:4px 8px}td.n{text-align:right;font-variant-numeric:tabular-nums}\n"
      "th{background:#f3f3f3}.faster{color:#137333;font-weight:bold}.slower{color:#b3261e;font-weight:bold}\n"
      "</style>\n</head>\n<body>\n";
  h += fmt::format("<h1>carbench bench ({})</h1>\n", htmlEscape(str(merged, "carbench_version")));
  if (cmp) {
    h += fmt::format("<p>Ratios against <code>{}</code>: new/old items per second, or old/new CPU time; above 1 is faster.</p>\n",
                     htmlEscape(str(merged["compare"], "against")));
  }
  for (const auto& [program, entries] : byProgram(merged)) {
    h += fmt::format("<h2>{}</h2>\n<table>\n<tr><th>name</th><th>time</th><th>cpu</th><th>iterations</th><th>items/s</th>"
                     "<th>counters</th>{}</tr>\n",
                     htmlEscape(program.empty() ? "benchmarks" : program), cmp ? "<th>ratio</th>" : "");
    for (const Json* e : entries) {
      h += fmt::format("<tr><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td>"
                       "<td>{}</td>",
                       htmlEscape(str(*e, "name")), htmlEscape(timeText(*e, "real_time")), htmlEscape(timeText(*e, "cpu_time")),
                       e->value("iterations", std::int64_t{0}), htmlEscape(siRate(number(*e, "items_per_second"))),
                       htmlEscape(countersText(*e)));
      if (cmp) {
        const double r = number(*e, "ratio");
        const char* cls = !std::isfinite(r) ? "" : r >= 1.05 ? "faster" : r <= 0.95 ? "slower" : "";
        h += fmt::format("<td class=\"n {}\" title=\"{}\">{}</td>", cls, htmlEscape(str(*e, "ratio_basis")), ratioText(*e));
      }
      h += "</tr>\n";
    }
    h += "</table>\n";
  }
  h += "</body>\n</html>\n";
  return h;
}

int runBench(const BenchOptions& o, const std::function<void(const std::string&)>& log) {
  const std::string dir = o.bench_dir.empty() ? defaultBenchDir() : o.bench_dir;
  const auto programs = benchPrograms(dir);
  for (const auto& p : programs) {
    if (access(p.c_str(), X_OK) != 0) {
      throw core::ConfigError(fmt::format("{}: no benchmark program there (build it: cmake --build build --target bench_sim "
                                          "bench_scenario, or pass --bench-dir)", p));
    }
  }
  Json old;
  if (!o.compare.empty()) old = core::loadJsonFile(o.compare);
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (!core::isFolder(o.out)) throw core::ConfigError(fmt::format("{}: cannot create the output folder", o.out));

  std::vector<std::pair<std::string, Json>> runs;
  int status = 0;
  for (const auto& p : programs) {
    const std::string name = fs::path(p).filename().string();
    const std::string json_file = (fs::path(o.out) / (name + ".json.tmp")).string();
    std::vector<std::string> argv = {p, "--benchmark_out=" + json_file, "--benchmark_out_format=json",
                                     fmt::format("--benchmark_min_time={:g}", o.min_time_s)};
    if (!o.filter.empty()) argv.push_back("--benchmark_filter=" + o.filter);
    if (log) log(fmt::format("running {}", p));
    const int code = core::runProgram(argv);
    if (code != 0) {
      if (log) log(fmt::format("{} exited with {}", p, code));
      fs::remove(json_file, ec);
      status = 1;
      continue;
    }
    if (!core::pathExists(json_file) || fs::file_size(json_file) == 0) {
      // --benchmark_filter matched nothing in this program: it writes no results.
      if (log) log(fmt::format("{}: no benchmark ran", name));
      fs::remove(json_file, ec);
      continue;
    }
    Json j = core::loadJsonFile(json_file);
    fs::remove(json_file, ec);
    runs.push_back({name, std::move(j)});
  }
  Json merged = mergeBenchmarks(runs);
  merged["min_time_s"] = o.min_time_s;
  for (std::size_t i = 0; i < merged["programs"].size(); ++i) {
    merged["programs"][i]["path"] = (fs::path(dir) / merged["programs"][i]["name"].get<std::string>()).string();
  }
  if (!o.compare.empty()) compareBenchmarks(merged, old, o.compare);
  scenario::writeFileAtomic((fs::path(o.out) / "bench.json").string(), merged.dump(2) + "\n");
  scenario::writeFileAtomic((fs::path(o.out) / "bench.md").string(), benchMarkdown(merged));
  scenario::writeFileAtomic((fs::path(o.out) / "bench.html").string(), benchHtml(merged));
  return status;
}

}  // namespace carbench::batch
