// carbench sweep --slurm on a real Slurm: a single-node cluster brought up by
// scripts/slurm-local.sh for this program and taken down at its end (docs/sweeps.md, "Slurm").
//
// The fault path, as a user meets it: a 40-case sweep as an array of 4 tasks, one task cancelled
// part-way (scancel), the dependent merge reporting the missing cases and exiting 1, the task
// resubmitted with the command carbench printed, a second merge equal to a local -j 2 run of the
// same sweep (summary.csv byte-identical, every case once). Slurm's refusals (an unknown
// partition, a time limit over the partition's, a malformed time) end in exit 2 with Slurm's
// message and nothing submitted.
//
// Without Slurm (not installed, or it cannot start here) every test is SKIPPED with the reason,
// and ctest counts the test as skipped, not passed. CARBENCH_REQUIRE_SLURM=1 (set by .ci/run)
// turns that skip into a failure.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/process.h"

namespace {

namespace fs = std::filesystem;
using carbench::core::ProgramOutput;
using carbench::core::runCaptured;

const std::string kSource = CARBENCH_TEST_DATA_DIR;
const std::string kCarbench = CARBENCH_BINARY_PATH;
const std::string kSweep = kSource + "/tests/batch/data/slurm_sweep.json";
constexpr int kShards = 4;
constexpr std::size_t kCases = 40;

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t lines(const fs::path& p) {
  const std::string t = readFile(p);
  return static_cast<std::size_t>(std::count(t.begin(), t.end(), '\n'));
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

ProgramOutput carbench(std::vector<std::string> args) {
  args.insert(args.begin(), kCarbench);
  return runCaptured(args);
}

// The cluster of this program: started once before the tests, stopped after them.
class Cluster {
 public:
  static fs::path dir() { return fs::temp_directory_path() / ("carbench_slurm_test_" + std::to_string(getpid())); }
  static std::string& skipReason() {
    static std::string reason;
    return reason;
  }
  static bool started() { return started_; }

  static void start() {
    for (const char* tool : {"sbatch", "slurmctld", "slurmd", "munged"}) {
      if (runCaptured({"sh", "-c", std::string("command -v ") + tool}).code != 0) {
        skipReason() = std::string("Slurm is not installed (no ") + tool + "; scripts/install-deps.sh --slurm installs it)";
        return;
      }
    }
    fs::remove_all(dir());
    const ProgramOutput r = runCaptured({kSource + "/scripts/slurm-local.sh", "start", dir().string()});
    if (r.code != 0) {
      skipReason() = "Slurm cannot start on this machine (scripts/slurm-local.sh start): " + trim(r.err);
      return;
    }
    setenv("SLURM_CONF", (dir() / "slurm.conf").c_str(), 1);
    setenv("CARBENCH_SLURM_LOCAL", dir().c_str(), 1);  // the jobs' processes carry it too: stop finds them
    started_ = true;
  }

  // Stops the cluster and checks that none of its processes is left running.
  static void stop() {
    if (!started_) return;
    const std::vector<pid_t> daemons = daemonPids();
    const ProgramOutput r = runCaptured({kSource + "/scripts/slurm-local.sh", "stop", dir().string()});
    EXPECT_EQ(r.code, 0) << r.err;
    const ProgramOutput status = runCaptured({kSource + "/scripts/slurm-local.sh", "status", dir().string()});
    EXPECT_EQ(status.code, 1) << "a process of the test cluster is still running:\n" << status.err;
    bool clean = r.code == 0 && status.code == 1;
    for (const pid_t pid : daemons) {
      EXPECT_FALSE(running(pid)) << "daemon " << pid << " is still running";
      clean = clean && !running(pid);
    }
    started_ = false;
    if (clean && !::testing::UnitTest::GetInstance()->Failed()) fs::remove_all(dir());  // else kept to look at
  }

 private:
  static std::vector<pid_t> daemonPids() {
    std::vector<pid_t> out;
    for (const char* f : {"slurmctld.pid", "slurmd.pid", "munge/munged.pid"}) {
      const std::string text = readFile(dir() / f);
      if (!text.empty()) out.push_back(static_cast<pid_t>(std::stol(text)));
    }
    return out;
  }
  // Alive and not a zombie (a daemon's parent here may never reap it).
  static bool running(pid_t pid) {
    if (kill(pid, 0) != 0) return false;
    const std::string stat = readFile("/proc/" + std::to_string(pid) + "/stat");
    const auto close = stat.rfind(')');
    return close != std::string::npos && close + 2 < stat.size() && stat[close + 2] != 'Z';
  }
  static inline bool started_ = false;
};

class SlurmEnvironment : public ::testing::Environment {
 public:
  void SetUp() override { Cluster::start(); }
  void TearDown() override { Cluster::stop(); }
};

const auto* const kEnvironment = ::testing::AddGlobalTestEnvironment(new SlurmEnvironment);

#define REQUIRE_SLURM()                                                                         \
  do {                                                                                          \
    if (!Cluster::started()) {                                                                  \
      const char* required = std::getenv("CARBENCH_REQUIRE_SLURM");                             \
      if (required != nullptr && std::string(required) == "1") FAIL() << Cluster::skipReason(); \
      GTEST_SKIP() << Cluster::skipReason();                                                    \
    }                                                                                           \
  } while (false)

fs::path workDir(const std::string& name) {
  const fs::path d = Cluster::dir() / "work" / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

std::string queue() { return trim(runCaptured({"squeue", "-h", "-o", "%i %T"}).out); }

// Whether `job` (an array, a task "A_K", or a plain job) has left the queue: every task ended.
bool ended(const std::string& job) {
  const ProgramOutput r = runCaptured({"squeue", "-h", "-j", job, "-o", "%i"});
  return r.code != 0 || trim(r.out).empty();
}

void waitEnded(const std::string& job, int seconds = 180) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  while (!ended(job)) {
    ASSERT_LT(std::chrono::steady_clock::now(), until) << "job " << job << " still queued after " << seconds << " s:\n" << queue();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

// "STATE EXIT" of a finished job from scontrol (no accounting here): "COMPLETED 0", "FAILED 1".
std::string outcome(const std::string& job) {
  const std::string s = runCaptured({"scontrol", "show", "job", "-o", job}).out;
  std::smatch state, code;
  std::regex_search(s, state, std::regex("JobState=(\\S+)"));
  std::regex_search(s, code, std::regex("ExitCode=(\\d+):"));
  return (state.empty() ? "?" : state[1].str()) + " " + (code.empty() ? "?" : code[1].str());
}

// The job ids in `carbench sweep --slurm`'s report.
std::pair<std::string, std::string> submittedIds(const std::string& report) {
  std::smatch a, m;
  std::regex_search(report, a, std::regex("array job (\\d+)"));
  std::regex_search(report, m, std::regex("merge job (\\d+)"));
  return {a.empty() ? "" : a[1].str(), m.empty() ? "" : m[1].str()};
}

std::set<std::string> caseIds(const fs::path& cases_jsonl, std::size_t* count) {
  std::set<std::string> ids;
  std::istringstream in(readFile(cases_jsonl));
  std::string line;
  *count = 0;
  while (std::getline(in, line)) {
    ids.insert(nlohmann::json::parse(line).at("id").get<std::string>());
    ++*count;
  }
  return ids;
}

TEST(SlurmSweep, RefusalsExitTwoWithSlurmsMessageAndSubmitNothing) {
  REQUIRE_SLURM();
  const fs::path out = workDir("refused");
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Case> cases{
      {{"--partition", "no_such_partition"}, "invalid partition"},
      {{"--time", "3:00:00"}, "time limit"},  // over the partition's MaxTime (EnforcePartLimits)
      {{"--time", "soon"}, "Invalid --time"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args{"sweep", kSweep, "--slurm", "--shards", "4", "--out", out.string()};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const ProgramOutput r = carbench(args);
    EXPECT_EQ(r.code, 2) << c.args.back() << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << "Slurm's own message is not shown:\n" << r.err;
    EXPECT_NE(r.err.find("nothing was submitted"), std::string::npos) << r.err;
    EXPECT_EQ(queue(), "") << "a job was submitted for " << c.args.back();
    EXPECT_FALSE(fs::exists(out.string() + ".shards")) << "the refused submission left its folder";
  }
  const ProgramOutput missing = carbench({"sweep", "no_such_sweep.json", "--slurm", "--out", out.string()});
  EXPECT_EQ(missing.code, 2) << missing.err;
  EXPECT_NE(missing.err.find("no_such_sweep.json"), std::string::npos) << missing.err;
  EXPECT_EQ(queue(), "");
}

TEST(SlurmSweep, DryRunPrintsTheScriptsAndWritesNothing) {
  REQUIRE_SLURM();
  const fs::path out = workDir("dry");
  const ProgramOutput r = carbench({"sweep", kSweep, "--slurm", "--shards", "4", "--cpus-per-task", "2", "--time", "00:05:00",
                                    "--sbatch=--mem=100M", "--out", out.string(), "--dry-run"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* line : {"#SBATCH --array=0-3", "#SBATCH --cpus-per-task=2", "#SBATCH --time=00:05:00", "#SBATCH --mem=100M",
                           "--shard \"$SLURM_ARRAY_TASK_ID/4\"", "--dependency=afterany:$jid", " merge "}) {
    EXPECT_NE(r.out.find(line), std::string::npos) << "no '" << line << "' in:\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(out.string() + ".shards"));
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(queue(), "");
}

// Waits until shard 1 has recorded a case (its task runs), then cancels that task.
void cancelTaskPartWay(const std::string& array, const fs::path& shard1) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (lines(shard1 / "cases.jsonl") < 1) {
    ASSERT_LT(std::chrono::steady_clock::now(), until) << "shard 1 recorded no case in 120 s:\n" << queue();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const ProgramOutput c = runCaptured({"scancel", array + "_1"});
  ASSERT_EQ(c.code, 0) << c.err;
}

TEST(SlurmSweep, CancelledTaskResubmittedMergesToTheLocalRun) {
  REQUIRE_SLURM();
  const fs::path local = workDir("local");
  const ProgramOutput l = carbench({"sweep", kSweep, "-j", "2", "--quiet", "--out", local.string()});
  ASSERT_EQ(l.code, 0) << l.err;

  const fs::path out = workDir("slurm");
  const fs::path shards = out.string() + ".shards";
  const ProgramOutput s = carbench({"sweep", kSweep, "--slurm", "--shards", std::to_string(kShards), "--cpus-per-task", "1",
                                    "--time", "00:10:00", "--out", out.string()});
  ASSERT_EQ(s.code, 0) << s.out << s.err;
  const auto [array, merge] = submittedIds(s.out);
  ASSERT_FALSE(array.empty() || merge.empty()) << s.out;
  ASSERT_NE(s.out.find("sbatch --parsable --array=K,L " + (shards / "sweep_array.sh").string()), std::string::npos) << s.out;

  cancelTaskPartWay(array, shards / "1");
  waitEnded(array);
  waitEnded(merge);
  const std::size_t recorded = lines(shards / "1" / "cases.jsonl");
  ASSERT_LT(recorded, kCases / kShards) << "task 1 finished before it was cancelled: the test proves nothing";
  EXPECT_EQ(outcome(array + "_1"), "CANCELLED 0");
  EXPECT_EQ(outcome(array + "_0"), "COMPLETED 0");
  // The first merge ran after the array (afterany), saw the incomplete shard and said so.
  EXPECT_EQ(outcome(merge), "FAILED 1");
  const std::string merge_log = readFile(shards / "logs" / ("slurm_test-merge_" + merge + ".log"));
  EXPECT_NE(merge_log.find("have no result"), std::string::npos) << merge_log;

  // The resubmission, as carbench printed it: the task continues its shard, then a new merge.
  const ProgramOutput again = runCaptured({"sbatch", "--parsable", "--array=1", (shards / "sweep_array.sh").string()});
  ASSERT_EQ(again.code, 0) << again.err;
  const std::string task = trim(again.out);
  const ProgramOutput remerge =
      runCaptured({"sbatch", "--parsable", "--dependency=afterany:" + task, (shards / "merge.sh").string()});
  ASSERT_EQ(remerge.code, 0) << remerge.err;
  const std::string merge2 = trim(remerge.out);
  waitEnded(task);
  waitEnded(merge2);
  EXPECT_EQ(outcome(merge2), "COMPLETED 0") << readFile(shards / "logs" / ("slurm_test-merge_" + merge2 + ".log"));
  const std::string task_log = readFile(shards / "logs" / ("slurm_test_" + task + "_1.log"));
  EXPECT_NE(task_log.find(std::to_string(recorded) + " resumed"), std::string::npos) << task_log;

  EXPECT_EQ(readFile(out / "summary.csv"), readFile(local / "summary.csv")) << "the merged sweep differs from the local run";
  std::size_t count = 0;
  const auto ids = caseIds(out / "cases.jsonl", &count);
  std::size_t local_count = 0;
  EXPECT_EQ(ids, caseIds(local / "cases.jsonl", &local_count));
  EXPECT_EQ(count, kCases);
  EXPECT_EQ(ids.size(), kCases);

  // A shard missing altogether: merge names it and exits 1.
  const ProgramOutput partial = carbench({"merge", (shards / "0").string(), (shards / "2").string(), (shards / "3").string(),
                                          "--out", (Cluster::dir() / "work" / "partial").string()});
  EXPECT_EQ(partial.code, 1) << partial.out << partial.err;
  EXPECT_NE(partial.err.find("missing shards: 1/4"), std::string::npos) << partial.err;
  // ... and merge.sh, when a task never wrote its folder, names the shard before merging the rest.
  fs::rename(shards / "3", shards / "3.away");
  const ProgramOutput script = runCaptured({"bash", (shards / "merge.sh").string()});
  fs::rename(shards / "3.away", shards / "3");
  EXPECT_EQ(script.code, 1) << script.out << script.err;
  EXPECT_NE(script.err.find("shard 3/4: no results in " + (shards / "3").string()), std::string::npos) << script.err;
  EXPECT_NE(script.err.find("missing shards: 3/4"), std::string::npos) << script.err;
}

}  // namespace
