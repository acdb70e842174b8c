// The scripts of carbench sweep --slurm (batch/slurm.h), without a cluster: what they hold, that
// bash accepts them, and what is refused. tests/batch/slurm/test_slurm.cc runs them on a real Slurm.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "batch/slurm.h"
#include "core/error.h"
#include "core/process.h"

namespace carbench::batch {
namespace {

namespace fs = std::filesystem;

SlurmJob job() {
  SlurmJob j;
  j.carbench = "/opt/car bench/carbench";
  j.sweep_file = "/home/u/it's/sweep.json";
  j.sets = {"duration_s=20", "controller.type=\"pid\""};
  j.name = "lag";
  j.shards = 8;
  j.cpus_per_task = 4;
  j.time = "01:30:00";
  j.partition = "short";
  j.sbatch_args = {"--mem=2G", "--account=lab"};
  j.shards_dir = "/shared/out/lag.shards";
  j.out = "/shared/out/lag";
  j.logs_dir = "/shared/logs";
  return j;
}

bool bashAccepts(const std::string& script, const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("carbench_slurm_script_" + name + ".sh");
  std::ofstream(p) << script;
  const auto r = core::runCaptured({"bash", "-n", p.string()});
  fs::remove(p);
  return r.code == 0;
}

TEST(SlurmScripts, ArrayScriptRunsOneShardPerTaskWithTheAskedResources) {
  const std::string s = slurmArrayScript(job());
  for (const char* line : {"#SBATCH --job-name=lag\n", "#SBATCH --array=0-7\n", "#SBATCH --cpus-per-task=4\n",
                           "#SBATCH --partition=short\n", "#SBATCH --time=01:30:00\n", "#SBATCH --mem=2G\n",
                           "#SBATCH --account=lab\n", "#SBATCH --requeue\n", "#SBATCH --output=/shared/logs/%x_%A_%a.log\n",
                           "'/opt/car bench/carbench' sweep '/home/u/it'\\''s/sweep.json' --set duration_s=20 --set "
                           "'controller.type=\"pid\"'",
                           "--shard \"$SLURM_ARRAY_TASK_ID/8\"", "--resume --out /shared/out/lag.shards/\"$SLURM_ARRAY_TASK_ID\""}) {
    EXPECT_NE(s.find(line), std::string::npos) << "no '" << line << "' in\n" << s;
  }
  // Every #SBATCH line comes before the first command (sbatch stops reading them there).
  EXPECT_LT(s.rfind("#SBATCH"), s.find("set -u"));
  EXPECT_EQ(s.find("SLURM_ARRAY_TASK_COUNT\""), std::string::npos) << "a resubmitted --array=K has a count of 1";
  EXPECT_TRUE(bashAccepts(s, "array"));
}

TEST(SlurmScripts, MergeScriptJoinsTheShardsThatExist) {
  const std::string s = slurmMergeScript(job());
  for (const char* line : {"#SBATCH --job-name=lag-merge\n", "#SBATCH --output=/shared/logs/%x_%j.log\n", "$(seq 0 7)",
                           "merge \"${dirs[@]}\" --out /shared/out/lag --replace"}) {
    EXPECT_NE(s.find(line), std::string::npos) << "no '" << line << "' in\n" << s;
  }
  EXPECT_EQ(s.find("--array"), std::string::npos);
  EXPECT_TRUE(bashAccepts(s, "merge"));
}

TEST(SlurmScripts, RefusesOptionsCarbenchSetsAndUnusableValues) {
  for (const std::string bad : {"--array=0-3", "-a", "--output=x.log", "-o", "--job-name=x", "-Jx", "--dependency=afterok:1",
                                "--time=1", "-p", "mem=2G", "", "--mem=1G\n#SBATCH --array=1"}) {
    SlurmJob j = job();
    j.sbatch_args = {bad};
    EXPECT_THROW(checkSlurmJob(j), core::ConfigError) << bad;
  }
  SlurmJob j = job();
  EXPECT_NO_THROW(checkSlurmJob(j));
  j.logs_dir = "/shared/my logs";
  EXPECT_THROW(checkSlurmJob(j), core::ConfigError);
  j = job();
  j.partition = "a b";
  EXPECT_THROW(checkSlurmJob(j), core::ConfigError);
}

TEST(SlurmScripts, SbatchParsableAnswers) {
  EXPECT_EQ(parseSbatchJobId("123\n"), "123");
  EXPECT_EQ(parseSbatchJobId("4567;cluster_a\n"), "4567");
  EXPECT_EQ(parseSbatchJobId(""), std::nullopt);
  EXPECT_EQ(parseSbatchJobId("Submitted batch job 12\n"), std::nullopt);
}

TEST(Process, CapturesBothStreamsAndTheExitCode) {
  const auto r = core::runCaptured({"sh", "-c", "echo out; echo err >&2; exit 3"});
  EXPECT_EQ(r.code, 3);
  EXPECT_EQ(r.out, "out\n");
  EXPECT_EQ(r.err, "err\n");
  EXPECT_EQ(core::runCaptured({"/no/such/program"}).code, 127);
  EXPECT_EQ(core::runProgram({"/bin/sh", "-c", "exit 0"}), 0);
  EXPECT_EQ(core::runProgram({"sh", "-c", "exit 3"}), 3);  // looked up on PATH
  EXPECT_EQ(core::runProgram({"/no/such/program"}), 127);
  EXPECT_EQ(core::runProgram({"sh", "-c", "kill -TERM $$"}), 128 + 15);
  EXPECT_EQ(core::shellQuote("a-b_c/d.e=1"), "a-b_c/d.e=1");
  EXPECT_EQ(core::shellQuote("it's"), "'it'\\''s'");
  EXPECT_EQ(core::shellQuote(""), "''");
}

}  // namespace
}  // namespace carbench::batch
