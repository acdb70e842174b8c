#include "scenario/results.h"

#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <openssl/evp.h>

#include "core/error.h"
#include "core/files.h"

#ifndef CARBENCH_VERSION
#define CARBENCH_VERSION "0.0.0"
#endif

namespace carbench::scenario {

namespace fs = std::filesystem;
using core::Json;

const char* version() { return CARBENCH_VERSION; }

std::string versionText() { return fmt::format("{} (commit {})", version(), commitId()); }

std::string sha256Hex(const std::string& text) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(text.data(), text.size(), digest, &len, EVP_sha256(), nullptr);
  std::string hex;
  for (unsigned int i = 0; i < len; ++i) hex += fmt::format("{:02x}", digest[i]);
  return hex;
}

static std::string configText(const Scenario& s) { return s.resolved.dump(2) + "\n"; }

std::optional<RunStatus> runStatusOf(const Json& result) {
  if (!result.is_object()) return std::nullopt;
  const auto it = result.find("status");
  if (it == result.end() || !it->is_string()) return std::nullopt;
  for (RunStatus s : {RunStatus::kOk, RunStatus::kFailed}) {
    if (it->get<std::string>() == runStatusName(s)) return s;
  }
  return std::nullopt;
}

Json resultJson(const Scenario& s, const RunResult& r) {
  Json j;
  j["scenario"] = r.scenario;
  j["seed"] = r.seed;
  j["version"] = version();
  j["commit"] = commitId();
  j["config_sha256"] = sha256Hex(configText(s));
  j["status"] = runStatusName(r.status);
  j["reason"] = r.reason;
  if (r.outcome != planning::NavOutcome::kNone) {
    j["outcome"] = planning::navOutcomeName(r.outcome);
    j["outcome_reason"] = r.outcome_reason;
  }
  j["sim_time_s"] = r.sim_time_s;
  j["wall_time_s"] = r.wall_time_s;
  j["real_time_factor"] = r.wall_time_s > 0 ? r.sim_time_s / r.wall_time_s : 0.0;
  Json metrics = Json::object();
  for (const auto& [k, v] : r.metrics) metrics[k] = v;
  j["metrics"] = metrics;
  Json criteria = Json::array();
  for (const auto& c : r.criteria) {
    criteria.push_back({{"metric", c.criterion.metric},
                        {"op", c.criterion.op == "max" ? "<=" : ">="},
                        {"expected", c.criterion.expected},
                        {"actual", c.actual},
                        {"pass", c.pass},
                        {"source", c.criterion.implicit ? "default" : "scenario"}});
  }
  j["criteria"] = criteria;
  j["pass"] = r.pass;
  return j;
}

void writeSuiteFile(const std::string& dir, const std::string& suite, const std::vector<std::string>& scenarios) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  const Json j{{"suite", suite}, {"version", version()}, {"commit", commitId()}, {"scenarios", scenarios}};
  writeFileAtomic((fs::path(dir) / "suite.json").string(), j.dump(2) + "\n");
}

void writeRunFolder(const std::string& dir, const Scenario& s, const RunResult& r) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!core::isFolder(dir)) throw core::ConfigError(fmt::format("{}: cannot create the output folder", dir));
  std::string csv =
      "t,truth_x,truth_y,truth_yaw,est_x,est_y,est_yaw,ref_x,ref_y,ref_yaw,cmd_v,cmd_omega,lateral_error,yaw_error\n";
  for (const auto& row : r.trajectory) {
    csv += fmt::format("{:.3f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.4f},{:.4f},{:.5f},{:.5f}\n",
                       row.t, row.truth.x, row.truth.y, row.truth.yaw, row.estimate.x, row.estimate.y, row.estimate.yaw,
                       row.reference.x, row.reference.y, row.reference.yaw, row.cmd_v, row.cmd_omega, row.lateral_error,
                       row.yaw_error);
  }
  writeFileAtomic((fs::path(dir) / "config.json").string(), configText(s));
  writeFileAtomic((fs::path(dir) / "trajectory.csv").string(), csv);
  // result.json last: its presence means the folder is complete.
  writeFileAtomic((fs::path(dir) / "result.json").string(), resultJson(s, r).dump(2) + "\n");
}

}  // namespace carbench::scenario
