// Shared pieces of the command line: the subcommand table and small helpers.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace carbench::scenario {
struct RunResult;
}  // namespace carbench::scenario

namespace carbench::app {

struct Command {
  CLI::App* app;
  std::function<int()> run;
};
// Every registered subcommand; runSelected() runs the one that was parsed.
std::vector<Command>& commands();

// Loads a model argument as `carbench check` does — an MJCF file as it is, a URDF as the car of a
// run on the flat world, anything else as a run's world.file (a name, barn:12, a map .yaml) —
// and says what it holds ("4 bodies, 61 geoms"). Throws core::ConfigError.
std::string loadModelArgument(const std::string& file);

// Before a long run: makes `path` writable as a file, creating its missing parent folders (as
// every --out folder is created); throws core::ConfigError when it names a folder or a parent
// is a file.
void prepareOutputFile(const std::string& path);
// Before a command writes into the --out folder `dir`: a folder that holds files is refused
// unless it holds one of `markers` (the command's own output from an earlier run, rewritten; a
// marker "*.tum" matches by extension) or `force` (--force) says to write beside them, so a
// mistyped --out never mixes results into someone's files. A new or empty folder is used as is.
// Throws core::ConfigError naming the folder, one of its files and the fix.
void checkOutFolderFree(const std::string& dir, const std::vector<std::string>& markers, bool force);
// Creates the output folder `path` (and its parents); throws core::ConfigError naming --out.
void createOutFolder(const std::string& path);
// createOutFolder as a scope: unless keep() is called, the folder is removed again at scope exit
// when this call created it, so a command that fails half-way leaves no folder behind.
class OutFolder {
 public:
  explicit OutFolder(const std::string& path);
  ~OutFolder();
  OutFolder(const OutFolder&) = delete;
  OutFolder& operator=(const OutFolder&) = delete;
  void keep() { keep_ = true; }

 private:
  std::string path_;
  bool created_ = false;
  bool keep_ = false;
};
// "NAME (seed N): ran" (or FAILED: reason), the first line of what run and render print.
void printRunStatus(const scenario::RunResult& r);
// Every metric of `r`, then every criterion with its verdict, one indented line each.
void printMetricsAndCriteria(const scenario::RunResult& r);
// Splits "a,b,c" on commas, trimming blanks. An empty item throws core::ConfigError
// "OPTION 'TEXT': an empty ITEM".
std::vector<std::string> splitList(const std::string& text, const std::string& option, const std::string& item = "item");

void addSimCommands(CLI::App& app);       // drive, model, check, params
void addScenarioCommands(CLI::App& app);  // run, validate, list
void addSweepCommands(CLI::App& app);     // sweep, merge              (app/sweep_commands.cc)
void addGateCommands(CLI::App& app);      // gate, baseline, bench     (app/gate_commands.cc)
void addReportCommands(CLI::App& app);    // report                    (app/report_commands.cc)
void addTuneCommands(CLI::App& app);      // tune                      (app/tune_commands.cc)
void addSlamCommands(CLI::App& app);      // posegraph, slam, eval-relations (app/slam_commands.cc)
void addRosCommands(CLI::App& app);       // score, tum, calibrate, ... (app/ros_commands.cc)
void addWorldCommands(CLI::App& app);     // world                     (app/world_commands.cc)

}  // namespace carbench::app
