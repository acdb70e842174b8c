// Internal: the sections a report page is made of, one function per folder kind.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "batch/results_folder.h"
#include "core/params.h"
#include "report/report.h"
#include "report/world_plan.h"

namespace carbench::report {

// State shared by the sections of one page: unique ids, the worlds already loaded, warnings.
class ReportContext {
 public:
  explicit ReportContext(const ReportOptions& options) : options_(options) {}

  const ReportOptions& options() const { return options_; }
  std::string nextId(const std::string& prefix);
  // The footprints of a world (by world.file as in config.json), loaded once per page. On a
  // world that cannot be found or loaded returns nullptr and sets `error`.
  const std::vector<Footprint>* worldFootprintsFor(const std::string& world, std::string* error);
  void warn(const std::string& message) { warnings_.push_back(message); }
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  const ReportOptions& options_;
  int next_id_ = 0;
  std::map<std::string, std::vector<Footprint>> worlds_;
  std::map<std::string, std::string> world_errors_;
  std::vector<std::string> warnings_;
};

struct Section {
  std::string html;
  std::string markdown;
};

// One run: header, plots, metric table. `level` is the heading level of its title (1 or 2).
Section runSection(const batch::CaseRecord& run, ReportContext& ctx, int level);
Section suiteSections(const batch::ResultsFolder& suite, ReportContext& ctx);
Section sweepSections(const batch::ResultsFolder& sweep, ReportContext& ctx);
// The league table (league_report.cc), for a sweep with a controller.type axis.
bool hasLeagueAxis(const batch::ResultsFolder& sweep);
Section leagueSections(const batch::ResultsFolder& sweep);
// A tuning folder's tune.json (tune_report.cc).
Section tuneSections(const core::Json& tune, const std::string& file, ReportContext& ctx);
Section gateSections(const core::Json& gate, const std::string& file, ReportContext& ctx);

// A value for tables: 4 significant digits, "-" for a missing or non-numeric value.
std::string formatMetric(const core::Json& value);

// j[key] when `j` is an object holding a number (a string) there, else `fallback`.
double numberOr(const core::Json& j, const std::string& key, double fallback);
std::string stringOr(const core::Json& j, const std::string& key, const std::string& fallback);

// A case's metric (result.json "metrics"), NaN when the case lacks it or it is not a number.
double caseMetric(const batch::CaseRecord& c, const std::string& metric);
// Whether a case passed its criteria (result.json "pass").
bool casePass(const batch::CaseRecord& c);

}  // namespace carbench::report
