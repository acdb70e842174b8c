#include "app/commands.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <fmt/format.h>

#include "app/cli.h"
#include "app/video_options.h"
#include "core/error.h"
#include "core/files.h"
#include "scenario/runner.h"

namespace carbench::app {

namespace fs = std::filesystem;

std::vector<Command>& commands() {
  static std::vector<Command> c;
  return c;
}

void prepareOutputFile(const std::string& path) {
  const fs::path target(path);
  if (core::isFolder(target)) throw core::ConfigError(fmt::format("{}: is a folder, expected a file name", path));
  if (!target.has_parent_path()) return;
  // The nearest ancestor that exists must be a folder; the missing ones are created, as every
  // --out folder is.
  for (fs::path p = target.parent_path(); !p.empty(); p = p.parent_path()) {
    if (core::pathExists(p) && !core::isFolder(p)) {
      throw core::ConfigError(fmt::format("{}: {} is a file, not a folder", path, p.string()));
    }
    if (core::pathExists(p) || p == p.parent_path()) break;
  }
  core::createFolder(target.parent_path().string(), path + ": folder");
}

void checkOutFolderFree(const std::string& dir, const std::vector<std::string>& markers, bool force) {
  if (force || !core::isFolder(dir)) return;
  std::error_code ec;
  std::string first;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    for (const auto& m : markers) {
      const bool by_extension = m.starts_with("*");
      if (by_extension ? name.ends_with(m.substr(1)) : name == m) return;
    }
    if (first.empty()) first = name;
  }
  if (first.empty()) return;
  throw core::ConfigError(fmt::format(
      "--out {}: the folder holds files that are not this command's output (e.g. {}); choose an empty or new folder, "
      "or pass --force to write beside them",
      dir, first));
}

void createOutFolder(const std::string& path) { core::createFolder(path, "--out"); }

OutFolder::OutFolder(const std::string& path) : path_(path), created_(!core::pathExists(path)) { createOutFolder(path); }

OutFolder::~OutFolder() {
  if (created_ && !keep_) {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
}

void printRunStatus(const scenario::RunResult& r) {
  fmt::print("{} (seed {}): {}{}\n", r.scenario, r.seed, r.ok() ? "ran" : "FAILED", r.reason.empty() ? "" : ": " + r.reason);
}

void printMetricsAndCriteria(const scenario::RunResult& r) {
  for (const auto& [k, v] : r.metrics) fmt::print("  {:<26} {:.4f}\n", k, v);
  for (const auto& c : r.criteria) {
    fmt::print("  criterion {} {} {:g}: actual {:.4f} -> {}\n", c.criterion.metric, c.criterion.op == "max" ? "<=" : ">=",
               c.criterion.expected, c.actual, c.pass ? "pass" : "FAIL");
  }
}

std::vector<std::string> splitList(const std::string& text, const std::string& option, const std::string& item) {
  std::vector<std::string> out;
  std::string part;
  std::stringstream in(text);
  while (std::getline(in, part, ',')) {
    while (!part.empty() && part.front() == ' ') part.erase(0, 1);
    while (!part.empty() && part.back() == ' ') part.pop_back();
    if (part.empty()) throw core::ConfigError(fmt::format("{} '{}': an empty {}", option, text, item));
    out.push_back(part);
  }
  return out;
}

namespace {

// Every numeric option, whatever command declares it: a FLOAT must be finite (CLI11 reads "nan"
// and "inf" as numbers), an INT must fit 64 bits (CLI11 2.1 saturates 99999999999999999999).
// The validators have no description, so --help keeps its type names.
void checkNumericOptions(CLI::App& app) {
  const CLI::Validator finite(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        return end != text.c_str() && !std::isfinite(v) ? fmt::format("{} is not a finite number", text) : std::string();
      },
      "");
  const CLI::Validator fits(
      [](std::string& text) -> std::string {
        errno = 0;
        char* end = nullptr;
        if (!text.empty() && text.front() == '-') (void)std::strtoll(text.c_str(), &end, 10);
        else (void)std::strtoull(text.c_str(), &end, 10);
        return errno == ERANGE ? fmt::format("{} does not fit a 64-bit integer", text) : std::string();
      },
      "");
  for (CLI::Option* o : app.get_options()) {
    const std::string type = o->get_type_name();
    if (type.rfind("FLOAT", 0) == 0) o->check(finite);
    if (type.rfind("INT", 0) == 0 || type.rfind("UINT", 0) == 0) o->check(fits);
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) checkNumericOptions(*sub);
}

}  // namespace

namespace {

bool& quietStdout() {
  static bool quiet = false;
  return quiet;
}

// Every command has --quiet: those with their own (run, sweep, slam, ...) decide what it keeps;
// for the others it sends the standard output to /dev/null, so errors and warnings (stderr)
// and the exit code remain.
void addQuietEverywhere() {
  for (auto& c : commands()) {
    if (c.app->get_option_no_throw("--quiet") != nullptr) continue;
    c.app->add_flag("--quiet", quietStdout(), "print nothing on stdout (errors and warnings still go to stderr; the exit code tells)");
  }
}

// CLI11's type names with their validators' descriptions, as a reader would write them:
// "INT:INT in [1 - 1024]" -> "INT in [1, 1024]", "TEXT:FILE" -> "FILE", "TEXT:{a,b}" -> "{a,b}",
// "FLOAT:NONNEGATIVE" -> "FLOAT >= 0"; anything else unchanged.
std::string readableTypeName(const std::string& full) {
  const auto colon = full.find(':');
  if (colon == std::string::npos) return full;
  const std::string base = full.substr(0, colon), rest = full.substr(colon + 1);
  if (rest.find(':') != std::string::npos) return full;
  if (rest.starts_with(base + " in [") && rest.ends_with("]")) {
    std::string range = rest.substr(base.size() + 5, rest.size() - base.size() - 6);
    const auto dash = range.find(" - ");
    if (dash == std::string::npos) return full;
    const std::string lo = range.substr(0, dash), hi = range.substr(dash + 3);
    if (hi == "9223372036854775807" || hi == "18446744073709551615" || hi == "2147483647") return fmt::format("{} >= {}", base, lo);
    return fmt::format("{} in [{}, {}]", base, lo, hi);
  }
  if (rest == "NONNEGATIVE") return base + " >= 0";
  if (rest == "POSITIVE") return base + " > 0";
  if (base == "TEXT" && (rest == "FILE" || rest == "DIR" || rest.starts_with("PATH") || rest.starts_with("{"))) {
    return rest == "PATH(existing)" ? "PATH" : rest;
  }
  return full;
}

// Every option's type shown as readableTypeName says (the validators still check; only their
// descriptions are replaced).
void tidyTypeNames() {
  for (auto& c : commands()) {
    for (CLI::Option* opt : c.app->get_options()) {
      const std::string full = opt->get_type_name(), tidy = readableTypeName(full);
      if (tidy == full) continue;
      for (int i = 0;; ++i) {
        try {
          opt->get_validator(i)->description("");
        } catch (const CLI::OptionNotFound&) {
          break;
        }
      }
      opt->type_name(tidy);
    }
  }
}

}  // namespace

void registerCommands(CLI::App& app) {
  addScenarioCommands(app);
  addSweepCommands(app);
  addGateCommands(app);
  addReportCommands(app);
  addRenderCommands(app);
  addTuneCommands(app);
  addSimCommands(app);
  addSlamCommands(app);
  addRosCommands(app);
  addWorldCommands(app);
  addQuietEverywhere();
  checkNumericOptions(app);
  tidyTypeNames();
}

int runSelected(CLI::App& app) {
  for (const auto& c : commands()) {
    if (!c.app->parsed()) continue;
    if (quietStdout() && std::freopen("/dev/null", "w", stdout) == nullptr) {
      throw core::ConfigError("--quiet: cannot redirect the output to /dev/null");
    }
    return c.run();
  }
  (void)app;
  return 2;
}

}  // namespace carbench::app
