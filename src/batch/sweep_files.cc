#include "batch/sweep_files.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>

#include <fmt/format.h>

#include "core/error.h"
#include "core/files.h"
#include "scenario/results.h"

namespace carbench::batch {

namespace fs = std::filesystem;
using core::Json;

namespace {

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string csvValue(const Json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return csvField(v.get<std::string>());
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_float()) return fmt::format("{}", v.get<double>());
  return csvField(v.dump());
}

}  // namespace

Json caseLine(const std::string& id, const Json& params, std::int64_t seed, const std::string& scenario_name,
              const Json& result) {
  return Json{{"id", id}, {"params", params}, {"seed", seed}, {"scenario", scenario_name}, {"result", result}};
}

Json caseLine(const CaseRecord& r) {
  const std::string name = r.result.is_object() && r.result.contains("scenario") && r.result["scenario"].is_string()
                               ? r.result["scenario"].get<std::string>()
                               : std::string();
  return caseLine(r.id, r.params, r.seed, name, r.result);
}

Json withoutWallClock(const Json& j) {
  Json out = j;
  Json* result = out.is_object() && out.contains("result") ? &out["result"] : &out;
  if (result->is_object()) {
    result->erase("wall_time_s");
    result->erase("real_time_factor");
  }
  return out;
}

Json sweepMeta(const Sweep& sweep, const std::vector<SweepCase>& cases, const std::optional<Shard>& shard,
               const Json& timing) {
  Json list = Json::array();
  for (const auto& c : cases) list.push_back({{"id", c.id}, {"params", c.params}, {"seed", c.seed}, {"scenario", c.scenario}});
  return Json{{"sweep", sweep.name},
              {"description", sweep.description},
              {"sweep_sha256", sweep.sha256},
              {"base", sweep.base},
              {"base_kind", sweep.base_kind},
              {"scenarios", sweep.scenarios},
              {"version", scenario::version()},
              {"commit", scenario::commitId()},
              {"axes", sweep.axes},
              {"set", sweep.set},
              {"random", sweep.random},
              {"seeds", sweep.seeds},
              {"cases", list},
              {"total", cases.size()},
              {"sweep_total", sweep.cases.size()},
              {"shard", shard ? Json(shard->text()) : Json(nullptr)},
              {"timing", timing}};
}

std::vector<CaseRecord> uniqueById(const std::vector<CaseRecord>& records) {
  std::map<std::string, const CaseRecord*> first;
  for (const auto& r : records) first.emplace(r.id, &r);
  std::vector<CaseRecord> out;
  for (const auto& [id, r] : first) out.push_back(*r);
  return out;
}

std::string summaryCsv(const std::vector<CaseRecord>& records) {
  const auto rows = uniqueById(records);
  std::set<std::string> params, metrics;
  for (const auto& r : rows) {
    for (const auto& [k, v] : r.params.items()) params.insert(k);
    if (r.result.contains("metrics") && r.result["metrics"].is_object()) {
      for (const auto& [k, v] : r.result["metrics"].items()) metrics.insert(k);
    }
  }
  // Cells appended one by one (operator+ chains on temporaries trip GCC 12's -Wrestrict).
  std::string out = "id,scenario,seed";
  auto cell = [&out](const std::string& text) {
    out += ',';
    out += text;
  };
  for (const auto& p : params) cell(csvField(p));
  for (const auto& m : metrics) cell(csvField(m));
  out += ",status,pass\n";
  for (const auto& r : rows) {
    out += csvField(r.id);
    cell(csvValue(r.result.value("scenario", Json())));
    cell(std::to_string(r.seed));
    for (const auto& p : params) cell(r.params.contains(p) ? csvValue(r.params[p]) : std::string());
    const Json metrics_json = r.result.value("metrics", Json::object());
    for (const auto& m : metrics) cell(metrics_json.contains(m) ? csvValue(metrics_json[m]) : std::string());
    cell(csvValue(r.result.value("status", Json())));
    cell(csvValue(r.result.value("pass", Json(false))));
    out += '\n';
  }
  return out;
}

CasesFile::CasesFile(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw core::ConfigError(fmt::format("{}: cannot open for appending: {}", path, std::strerror(errno)));
  // Held while this process writes; a file system without locks (some network mounts answer
  // ENOLCK) is used without one.
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK) {
    ::close(fd_);
    fd_ = -1;
    throw core::ConfigError(fmt::format("{}: another carbench sweep is writing this folder", path));
  }
}

CasesFile::~CasesFile() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock
}

void CasesFile::dropPartialLine() {
  std::lock_guard lock(mutex_);
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || st.st_size == 0) return;
  // Scan back from the end for the last newline.
  off_t end = st.st_size;
  char buf[4096];
  off_t keep = 0;
  while (end > 0) {
    const off_t start = std::max<off_t>(0, end - static_cast<off_t>(sizeof buf));
    const auto n = ::pread(fd_, buf, static_cast<std::size_t>(end - start), start);
    if (n <= 0) throw core::ConfigError(fmt::format("{}: read failed: {}", path_, std::strerror(errno)));
    bool found = false;
    for (auto i = n; i > 0; --i) {
      if (buf[i - 1] == '\n') {
        keep = start + static_cast<off_t>(i);
        found = true;
        break;
      }
    }
    if (found) break;
    end = start;
  }
  if (keep == st.st_size) return;
  if (::ftruncate(fd_, keep) != 0) throw core::ConfigError(fmt::format("{}: cannot truncate: {}", path_, std::strerror(errno)));
  ::fsync(fd_);
}

void CasesFile::append(const std::string& line) {
  const std::string text = line + "\n";
  std::lock_guard lock(mutex_);
  std::size_t done = 0;
  while (done < text.size()) {
    const auto n = ::write(fd_, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw core::ConfigError(fmt::format("{}: write failed: {}", path_, std::strerror(errno)));
    }
    done += static_cast<std::size_t>(n);
  }
  ::fdatasync(fd_);
}

void CasesFile::replace(const std::string& text) {
  std::lock_guard lock(mutex_);
  scenario::writeFileAtomic(path_, text);
  const int fd = ::open(path_.c_str(), O_RDWR | O_APPEND | O_CLOEXEC);
  if (fd < 0) throw core::ConfigError(fmt::format("{}: cannot open for appending: {}", path_, std::strerror(errno)));
  ::flock(fd, LOCK_EX | LOCK_NB);
  ::close(fd_);
  fd_ = fd;
}

void checkOutputFolder(const std::string& dir, bool resume) {
  const fs::path p(dir);
  if (!core::pathExists(p)) return;
  if (!core::isFolder(p)) throw core::ConfigError(fmt::format("{}: exists and is not a folder", dir));
  if (fs::is_empty(p)) return;
  const bool is_sweep = core::pathExists(p / "sweep.json") || core::pathExists(p / "cases.jsonl");
  if (!resume) {
    if (is_sweep) {
      throw core::ConfigError(fmt::format(
          "{}: already holds a sweep (sweep.json, cases.jsonl); nothing was changed. Use --resume to continue it, or "
          "choose another --out",
          dir));
    }
    throw core::ConfigError(fmt::format("{}: exists and is not empty; nothing was changed. Choose another --out", dir));
  }
  if (!core::isFile(p / "sweep.json")) {
    throw core::ConfigError(fmt::format("{}: --resume: not a sweep folder (no sweep.json); nothing was changed", dir));
  }
}

}  // namespace carbench::batch
