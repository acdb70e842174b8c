// Sweeps: expansion (grid, ranges, random draws, stable ids), running on worker threads (results
// independent of -j), kill-and-resume of the real command, shards and their merge (also through
// GNU parallel, as a user would), and bad input that is refused without touching anything.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "batch/results_folder.h"
#include "batch/sweep.h"
#include "batch/sweep_files.h"
#include "batch/sweep_merge.h"
#include "scenario/results.h"
#include "batch/sweep_run.h"
#include "core/error.h"
#include "support/config_error.h"

extern char** environ;

namespace carbench::batch {
namespace {

namespace fs = std::filesystem;
using core::Json;

std::string dataPath(const std::string& rel) { return (fs::path(CARBENCH_TEST_DATA_DIR) / rel).string(); }

fs::path testRoot() { return fs::temp_directory_path() / fmt::format("carbench_sweep_{}", getpid()); }

// Removes this process's scratch folders when every test passed (kept for a look otherwise).
class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    if (::testing::UnitTest::GetInstance()->Passed()) {
      std::error_code ec;
      fs::remove_all(testRoot(), ec);
    }
  }
};
[[maybe_unused]] ::testing::Environment* const kScratchCleanup = ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

fs::path freshDir(const std::string& name) {
  const fs::path d = testRoot() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void writeFile(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// Every file of a folder with its bytes (to prove that something was left untouched).
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = readFile(e.path());
  }
  return out;
}

// The tiny base: the standard track cut to a 1 m line and 6 simulated seconds.
Json tinySweep(const Json& grid, const std::string& name = "tiny") {
  Json j{{"name", name},
         {"base", dataPath("scenarios/standard_track.json")},
         {"set", {{"path.segments", Json::array({{{"type", "line"}, {"length_m", 1.0}}})}, {"duration_s", 6}}}};
  if (!grid.is_null()) j["grid"] = grid;
  return j;
}

std::string writeSweep(const fs::path& dir, const Json& sweep, const std::string& file = "sweep.json") {
  const fs::path p = dir / file;
  writeFile(p, sweep.dump(2));
  return p.string();
}

std::string errorOf(const std::string& file) {
  return test_support::errorOf([&] { loadSweep(file); });
}

// cases.jsonl as id -> line without the wall-clock fields; every line must parse, and no id
// may appear twice.
std::map<std::string, Json> casesById(const fs::path& dir) {
  std::map<std::string, Json> out;
  std::istringstream in(readFile(dir / "cases.jsonl"));
  std::string line;
  while (std::getline(in, line)) {
    const Json j = Json::parse(line);  // throws on a broken line
    const std::string id = j.at("id").get<std::string>();
    EXPECT_TRUE(out.emplace(id, withoutWallClock(j)).second) << "case " << id << " is in " << dir << " twice";
  }
  return out;
}

Json sweepJsonWithoutTiming(const fs::path& dir) {
  Json j = core::loadJsonFile((dir / "sweep.json").string());
  j.erase("timing");
  return j;
}

std::set<std::string> ids(const Sweep& s) {
  std::set<std::string> out;
  for (const auto& c : s.cases) out.insert(c.id);
  return out;
}

SweepRunOptions quietRun(const fs::path& out, int jobs) {
  SweepRunOptions o;
  o.out = out.string();
  o.jobs = jobs;
  o.progress = ProgressMode::kNone;
  return o;
}

// ---------------------------------------------------------------------------------------------
// The carbench command, for the tests that run it as a user would. Located relative to this
// test binary (build/tests/batch/test_batch -> build/src/app/carbench), or CARBENCH_BINARY.

std::string carbenchBinary() {
  if (const char* env = std::getenv("CARBENCH_BINARY"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const fs::path p = (self.parent_path() / ".." / ".." / "src" / "app" / "carbench").lexically_normal();
  return fs::is_regular_file(p) ? p.string() : std::string();
}

#define REQUIRE_CARBENCH(var)                                                         \
  const std::string var = carbenchBinary();                                           \
  if (var.empty()) GTEST_SKIP() << "the carbench binary was not found next to the tests " \
                                   "(build it, or set CARBENCH_BINARY)"

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Runs a shell command line; returns its exit code, its output in *output.
int shell(const std::string& command, std::string* output = nullptr) {
  const fs::path log = fs::temp_directory_path() / fmt::format("carbench_sweep_{}_shell.log", getpid());
  const int status = std::system((command + " >" + quote(log.string()) + " 2>&1").c_str());
  if (output != nullptr) *output = readFile(log);
  fs::remove(log);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

std::size_t completeLines(const fs::path& file) {
  const std::string text = readFile(file);
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

// ---------------------------------------------------------------------------------------------
// Expansion

TEST(SweepExpansion, GridProductRangesAndSeeds) {
  const auto d = freshDir("grid");
  Json j = tinySweep({{"controller.lookahead_gain", {0.3, 0.5, 0.7}},
                      {"car.motor.tau_s", {{"from", 0.04}, {"to", 0.2}, {"steps", 5}}}});
  j["set"]["controller.lookahead.mode"] = "gain";
  j["seeds"] = {1, 2};
  const Sweep s = loadSweep(writeSweep(d, j));
  EXPECT_EQ(s.name, "tiny");
  ASSERT_EQ(s.cases.size(), 3u * 5u * 2u);
  std::set<double> taus, gains;
  std::set<std::int64_t> seeds;
  for (const auto& c : s.cases) {
    taus.insert(c.params["car.motor.tau_s"].get<double>());
    gains.insert(c.params["controller.lookahead_gain"].get<double>());
    seeds.insert(c.seed);
    // The override reached the scenario.
    const scenario::Scenario sc = loadCaseScenario(c);
    EXPECT_EQ(sc.resolved["car"]["motor"]["tau_s"], c.params["car.motor.tau_s"]);
    EXPECT_EQ(sc.resolved["duration_s"], 6);
    EXPECT_EQ(sc.resolved["controller"]["lookahead"]["mode"], "gain");
    EXPECT_EQ(c.config_sha256.size(), 64u);
    EXPECT_EQ(c.scenario, "standard_track");
    EXPECT_EQ(c.id.size(), 13u);
    EXPECT_EQ(c.id[0], 'c');
  }
  EXPECT_EQ(taus, (std::set<double>{0.04, 0.08, 0.12, 0.16, 0.2})) << "from/to/steps: rounded to 12 digits";
  EXPECT_EQ(gains, (std::set<double>{0.3, 0.5, 0.7}));
  EXPECT_EQ(seeds, (std::set<std::int64_t>{1, 2}));
  EXPECT_TRUE(std::is_sorted(s.cases.begin(), s.cases.end(), [](const auto& a, const auto& b) { return a.id < b.id; }));
  EXPECT_EQ(s.axes.size(), 2u);
  EXPECT_EQ(s.axes[0]["key"], "car.motor.tau_s");
  EXPECT_EQ(s.axes[0]["values"].size(), 5u);

  // Without "seeds" every case runs with the base scenario's own seed; one step is "from".
  j = tinySweep({{"car.motor.tau_s", {{"from", 0.05}, {"to", 0.5}, {"steps", 1}}}});
  const Sweep one = loadSweep(writeSweep(d, j, "one.json"));
  ASSERT_EQ(one.cases.size(), 1u);
  EXPECT_EQ(one.cases[0].seed, 1);
  EXPECT_EQ(one.cases[0].params["car.motor.tau_s"], 0.05);
}

TEST(SweepExpansion, RandomDrawsAreReproducibleAndSeeded) {
  const auto d = freshDir("random");
  auto sweepWithSeed = [&](int seed) {
    Json j = tinySweep(nullptr);
    j["random"] = {{"seed", seed},
                   {"draws", 6},
                   {"axes",
                    {{"sensors.imu.gyro_noise_std", {{"uniform", {0.0005, 0.002}}}},
                     {"car.calibration.track_error_m", {{"normal", {0.0, 0.001}}}},
                     {"controller.type", {{"choice", {"pure_pursuit", "stanley"}}}}}}};
    j["seeds"] = {1, 2};
    return loadSweep(writeSweep(d, j, fmt::format("r{}.json", seed)));
  };
  const Sweep a = sweepWithSeed(7);
  const Sweep again = sweepWithSeed(7);
  const Sweep other = sweepWithSeed(8);
  ASSERT_EQ(a.cases.size(), 12u);
  EXPECT_EQ(ids(a), ids(again));
  EXPECT_EQ(a.sha256, again.sha256);
  for (std::size_t i = 0; i < a.cases.size(); ++i) EXPECT_EQ(a.cases[i].params, again.cases[i].params);
  std::set<std::string> common;
  for (const auto& id : ids(a)) {
    if (ids(other).count(id)) common.insert(id);
  }
  EXPECT_TRUE(common.empty()) << "another random seed draws other values";
  for (const auto& c : a.cases) {
    const double g = c.params["sensors.imu.gyro_noise_std"].get<double>();
    EXPECT_GE(g, 0.0005);
    EXPECT_LE(g, 0.002);
    EXPECT_LT(std::abs(c.params["car.calibration.track_error_m"].get<double>()), 0.006);
    EXPECT_TRUE(c.params["controller.type"] == "pure_pursuit" || c.params["controller.type"] == "stanley");
  }
}

TEST(SweepExpansion, IdsDoNotChangeWhenTheFileGrowsOrIsReordered) {
  const auto d = freshDir("ids");
  const std::string b = Json(dataPath("scenarios/standard_track.json")).dump();
  const std::string set = R"("set": {"duration_s": 6, "path.segments": [{"type": "line", "length_m": 1.0}]})";
  writeFile(d / "a.json", R"({"name": "g", "base": )" + b + ", " + set +
                              R"(, "grid": {"car.motor.tau_s": [0.05, 0.1], "controller.type": ["pid", "stanley"]}, "seeds": [1, 2]})");
  // The same sweep written in another order.
  writeFile(d / "b.json", R"({"seeds": [1, 2], "grid": {"controller.type": ["pid", "stanley"], "car.motor.tau_s": [0.05, 0.1]}, )" +
                              set + R"(, "base": )" + b + R"(, "name": "g"})");
  // Grown: one more value on an axis, a value inserted in front on the other.
  writeFile(d / "c.json", R"({"name": "g", "base": )" + b + ", " + set +
                              R"(, "grid": {"car.motor.tau_s": [0.02, 0.05, 0.1], "controller.type": ["pid", "stanley", "sliding_mode"]}, "seeds": [1, 2]})");
  const Sweep a = loadSweep((d / "a.json").string());
  const Sweep reordered = loadSweep((d / "b.json").string());
  const Sweep grown = loadSweep((d / "c.json").string());
  EXPECT_EQ(a.cases.size(), 8u);
  EXPECT_EQ(ids(a), ids(reordered));
  EXPECT_EQ(a.sha256, reordered.sha256);
  EXPECT_EQ(grown.cases.size(), 18u);
  for (const auto& id : ids(a)) EXPECT_TRUE(ids(grown).count(id)) << id << " changed when the sweep grew";
  EXPECT_NE(a.sha256, grown.sha256) << "a grown sweep is another sweep (resume refuses it)";
  EXPECT_EQ(caseId("standard_track", Json{{"car.motor.tau_s", 0.05}, {"controller.type", "pid"}}, 2),
            caseId("standard_track", Json{{"controller.type", "pid"}, {"car.motor.tau_s", 0.05}}, 2));
}

TEST(SweepExpansion, SuiteBasesAndSeedRanges) {
  const auto d = freshDir("suite");
  // A suite of three scenarios, each shortened.
  Json suite{{"name", "three"}, {"scenarios", Json::array()}};
  for (const char* f : {"standard_track", "queue_drop", "calibration_error"}) {
    suite["scenarios"].push_back({{"file", dataPath(std::string("scenarios/") + f + ".json")}, {"set", {{"duration_s", 2}}}});
  }
  writeFile(d / "three.json", suite.dump());
  const Json j{{"suite", (d / "three.json").string()},
               {"grid", {{"car.motor.tau_s", {0.06, 0.1}}}},
               {"seeds", {{"from", 3}, {"to", 4}}}};
  const Sweep s = loadSweep(writeSweep(d, j, "smoke_tau.json"));
  EXPECT_EQ(s.name, "smoke_tau");
  EXPECT_EQ(s.base_kind, "suite");
  ASSERT_EQ(s.scenarios.size(), 3u);
  EXPECT_EQ(s.cases.size(), 3u * 2u * 2u);
  std::set<std::string> names;
  for (const auto& c : s.cases) {
    names.insert(c.scenario);
    EXPECT_TRUE(c.seed == 3 || c.seed == 4);
  }
  EXPECT_EQ(names.size(), 3u);
  // A seeds-only sweep: no axes, one case per base and seed.
  const Json seeds_only{{"suite", (d / "three.json").string()}, {"seeds", {1, 2, 3}}};
  EXPECT_EQ(loadSweep(writeSweep(d, seeds_only, "seeds.json")).cases.size(), 9u);
}

TEST(SweepExpansion, ShardsPartitionTheCases) {
  const auto d = freshDir("shards");
  Json j = tinySweep({{"car.motor.tau_s", {0.04, 0.06, 0.08, 0.1, 0.12}}, {"controller.type", {"pid", "stanley"}}});
  j["seeds"] = {1, 2, 3};
  const Sweep s = loadSweep(writeSweep(d, j));
  ASSERT_EQ(s.cases.size(), 30u);
  std::multiset<std::string> all;
  for (int k = 0; k < 4; ++k) {
    const auto part = shardCases(s.cases, parseShard(fmt::format("{}/4", k)));
    EXPECT_GE(part.size(), 7u);
    EXPECT_LE(part.size(), 8u);
    for (const auto& c : part) all.insert(c.id);
  }
  EXPECT_EQ(all.size(), 30u);
  EXPECT_EQ(std::set<std::string>(all.begin(), all.end()), ids(s));
  EXPECT_EQ(shardCases(s.cases, std::nullopt).size(), 30u);
  EXPECT_EQ(parseShard("2/5").text(), "2/5");
  for (const char* bad : {"4/4", "-1/4", "1", "a/b", "1/0", "", "1/4/2", " 1/4"}) {
    EXPECT_THROW(parseShard(bad), core::ConfigError) << bad;
  }
}

TEST(SweepExpansion, AScenarioEditedAfterValidationIsCaught) {
  const auto d = freshDir("edited");
  fs::copy_file(dataPath("scenarios/standard_track.json"), d / "base.json");
  Json j = tinySweep({{"car.motor.tau_s", {0.05, 0.1}}});
  j["base"] = "base.json";  // relative to the sweep file
  const Sweep s = loadSweep(writeSweep(d, j));
  EXPECT_EQ(loadCaseScenario(s.cases[0]).name, "standard_track");
  Json base = core::loadJsonFile((d / "base.json").string());
  base["driver"]["rate_hz"] = 20;
  writeFile(d / "base.json", base.dump());
  EXPECT_THROW(loadCaseScenario(s.cases[0]), core::ConfigError);
  EXPECT_NE(loadSweep((d / "sweep.json").string()).sha256, s.sha256) << "the sweep's identity covers its scenarios";
}

// A stand-in for a the-barn-challenge checkout holding BARN's test list (worlds 0, 6, ..., 294):
// every world is tests/data/barn_original's world 0.
std::string fakeBarnCheckout() {
  const fs::path barn = freshDir("barn_checkout") / "jackal_helper" / "worlds" / "BARN";
  fs::create_directories(barn / "path_files");
  const fs::path original = dataPath("tests/data/barn_original");
  for (int n = 0; n < 300; n += 6) {
    fs::create_symlink(original / "world_0.world.xz", barn / fmt::format("world_{}.world.xz", n));
    fs::create_symlink(original / "path_files" / "path_0.npy", barn / "path_files" / fmt::format("path_{}.npy", n));
  }
  return barn.parent_path().parent_path().parent_path().string();
}

TEST(SweepExpansion, ShippedSweepsLoadAndAreSmall) {
  const std::string checkout = fakeBarnCheckout();
  int n = 0;
  for (const auto& e : fs::directory_iterator(dataPath("scenarios/sweeps"))) {
    if (e.path().extension() != ".json") continue;
    SCOPED_TRACE(e.path().string());
    // barn_test50 needs BARN's worlds 200-299, which are not shipped: it names a checkout.
    const bool needs_checkout = e.path().stem() == "barn_test50";
    const Sweep s = loadSweep(e.path().string(), needs_checkout ? std::vector<std::string>{"world.generator.barn_dir=" + checkout}
                                                                : std::vector<std::string>{});
    EXPECT_EQ(s.name, e.path().stem().string());
    EXPECT_FALSE(s.description.empty());
    EXPECT_GE(s.cases.size(), 10u);
    // The navigation benchmarks (issue 7) are the exception: barn.json is every shipped BARN
    // world x 3 seeds (also its known-map upper bound), barn_test50.json BARN's 50 test worlds x 3,
    // corridors.json 100 generated corridors.
    const bool benchmark = s.name == "barn" || s.name == "barn_known_map" || s.name == "barn_test50" || s.name == "corridors";
    EXPECT_LE(s.cases.size(), benchmark ? 600u : 60u) << "keep shipped sweeps to a few minutes on 2 cores";
    if (needs_checkout) {
      EXPECT_EQ(s.cases.size(), 150u);
    }
    ++n;
  }
  EXPECT_GE(n, 3);
}

TEST(SweepExpansion, BarnTestListWithoutACheckoutStopsAtLoadNamingTheFirstMissingWorld) {
  const std::string e = errorOf(dataPath("scenarios/sweeps/barn_test50.json"));
  EXPECT_NE(e.find("barn_test50.json: the case world.file=\"barn:204\""), std::string::npos) << e;
  EXPECT_NE(e.find("world_204.csv does not exist"), std::string::npos) << e;
  EXPECT_NE(e.find("set world.generator.barn_dir"), std::string::npos) << e;
}

TEST(SweepExpansion, BadSweepFilesNameTheFileAndTheKey) {
  const auto d = freshDir("bad");
  writeFile(d / "broken.json", R"({"name": "x", "grid": {)");
  EXPECT_NE(errorOf((d / "broken.json").string()).find("broken.json"), std::string::npos);

  auto expectError = [&](Json j, const std::string& needle) {
    const std::string file = writeSweep(d, j, "case.json");
    const std::string e = errorOf(file);
    EXPECT_NE(e.find(needle), std::string::npos) << "expected '" << needle << "' in: " << e;
    EXPECT_NE(e.find("case.json"), std::string::npos) << e;
  };
  Json j = tinySweep({{"controller.lookahed_gain", {0.3, 0.5}}});
  expectError(j, "lookahed_gain");  // an axis naming a key that does not exist
  expectError(tinySweep({{"car.motor.tau_s", {-1.0}}}), "car.motor.tau_s");  // out of range
  expectError(tinySweep({{"car.motor.tau_s", Json::array()}}), "grid.car.motor.tau_s");  // empty product
  expectError(tinySweep({{"car.motor.tau_s", {{"from", 0.1}, {"to", 0.2}, {"steps", 0}}}}), "grid.car.motor.tau_s");
  expectError(tinySweep({{"car.motor.tau_s", {{"from", 0.1}, {"to", 0.2}}}}), "steps");
  expectError(tinySweep({{"car.motor.tau_s", {0.1, 0.1}}}), "twice");
  expectError(tinySweep(Json::object()), "grid");  // no axes at all in an explicit grid
  j = tinySweep({{"duration_s", {5, 6}}});
  expectError(j, "also in \"set\"");
  j = tinySweep({{"car.motor.tau_s", {0.1}}});
  j["colour"] = "red";
  expectError(j, "colour");
  j = tinySweep({{"car.motor.tau_s", {0.1}}});
  j["suite"] = dataPath("scenarios/suites/smoke.json");
  expectError(j, "exactly one");
  j = tinySweep({{"car.motor.tau_s", {0.1}}});
  j["base"] = "nowhere.json";
  expectError(j, "nowhere.json");
  j = tinySweep(nullptr);
  j["random"] = {{"draws", 0}, {"axes", {{"car.motor.tau_s", {{"uniform", {0.05, 0.1}}}}}}};
  expectError(j, "random.draws");
  j["random"] = {{"draws", 3}, {"axes", {{"car.motor.tau_s", {{"gaussian", {0.05, 0.1}}}}}}};
  expectError(j, "gaussian");
  j["random"] = {{"draws", 3}, {"axes", {{"car.motor.tau_s", {{"uniform", {0.2, 0.1}}}}}}};
  expectError(j, "lo <= hi");
  j = tinySweep({{"car.motor.tau_s", {0.1}}});
  j["seeds"] = Json::array();
  expectError(j, "seeds");
  j["seeds"] = {1, 1};
  expectError(j, "twice");
  j["seeds"] = {-3};
  expectError(j, "seeds[0]");
  j = tinySweep({{"car.motor.tau_s", {0.1}}});
  j["set"]["controller.typ"] = "pid";
  expectError(j, "controller.typ");
}

// ---------------------------------------------------------------------------------------------
// Running

TEST(SweepRun, WorkerCountDoesNotChangeResults) {
  const auto d = freshDir("jobs");
  Json j = tinySweep({{"car.motor.tau_s", {0.05, 0.15}}, {"controller.type", {"pure_pursuit", "stanley"}}});
  j["seeds"] = {1, 2};
  const Sweep s = loadSweep(writeSweep(d, j));
  const auto r1 = runSweep(s, quietRun(d / "j1", 1));
  const auto r2 = runSweep(s, quietRun(d / "j2", 2));
  EXPECT_EQ(r1.jobs, 1);
  EXPECT_EQ(r2.jobs, 2);
  EXPECT_EQ(r1.ran, 8u);
  EXPECT_EQ(r2.records.size(), 8u);
  const auto a = casesById(d / "j1");
  const auto b = casesById(d / "j2");
  EXPECT_EQ(a.size(), 8u);
  EXPECT_EQ(a, b);
  EXPECT_EQ(readFile(d / "j1" / "summary.csv"), readFile(d / "j2" / "summary.csv"));
  EXPECT_EQ(sweepJsonWithoutTiming(d / "j1"), sweepJsonWithoutTiming(d / "j2"));
  // Each case ran its own parameters and seed.
  for (const auto& c : s.cases) EXPECT_EQ(a.at(c.id)["result"]["config_sha256"], c.config_sha256);
  for (const auto& [id, line] : a) {
    EXPECT_EQ(line["result"]["seed"], line["seed"]);
    EXPECT_EQ(line["result"]["status"], "ok") << line["result"]["reason"];
    EXPECT_TRUE(line["result"].contains("metrics"));
  }
  EXPECT_NE(a.begin()->second["result"]["metrics"], std::next(a.begin())->second["result"]["metrics"]);

  // The folder reads back as a sweep.
  const ResultsFolder f = loadResultsFolder((d / "j2").string());
  EXPECT_EQ(f.kind, "sweep");
  EXPECT_EQ(f.name, "tiny");
  EXPECT_EQ(f.cases.size(), 8u);
  EXPECT_EQ(f.meta["total"], 8);
  EXPECT_TRUE(f.meta["shard"].is_null());
  EXPECT_EQ(f.meta["timing"]["jobs"], 2);
  EXPECT_EQ(f.meta["sweep_sha256"], s.sha256);

  // summary.csv: a header with the parameters and metrics, one row per case sorted by id.
  std::istringstream csv(readFile(d / "j1" / "summary.csv"));
  std::string header, row;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("id,scenario,seed,car.motor.tau_s,controller.type,", 0), 0u) << header;
  EXPECT_NE(header.find(",lateral_rms_m,"), std::string::npos);
  EXPECT_EQ(header.substr(header.size() - 12), ",status,pass");
  std::vector<std::string> row_ids;
  while (std::getline(csv, row)) row_ids.push_back(row.substr(0, row.find(',')));
  EXPECT_EQ(row_ids.size(), 8u);
  EXPECT_TRUE(std::is_sorted(row_ids.begin(), row_ids.end()));
}

TEST(SweepRun, AFailingCaseIsRecordedAndTheSweepGoesOn) {
  const auto d = freshDir("failing");
  // criteria.lateral_rms_m.max = 0 cannot pass; 0.5 does.
  const Json j = tinySweep({{"criteria.lateral_rms_m.max", {0.0, 0.5}}});
  const Sweep s = loadSweep(writeSweep(d, j));
  const auto r = runSweep(s, quietRun(d / "out", 2));
  EXPECT_EQ(r.records.size(), 2u);
  EXPECT_EQ(r.failed, 1u);
  for (const auto& c : r.records) {
    EXPECT_EQ(c.result["pass"], c.params["criteria.lateral_rms_m.max"] == 0.5) << c.params.dump();
  }
}

TEST(SweepRun, ExistingFoldersAreNeverOverwritten) {
  const auto d = freshDir("existing");
  const Sweep s = loadSweep(writeSweep(d, tinySweep({{"car.motor.tau_s", {0.05, 0.1}}})));
  runSweep(s, quietRun(d / "out", 2));
  const auto before = snapshot(d / "out");
  ASSERT_EQ(before.size(), 3u);  // cases.jsonl, summary.csv, sweep.json

  EXPECT_THROW(runSweep(s, quietRun(d / "out", 2)), core::ConfigError) << "an existing sweep without --resume";
  EXPECT_EQ(snapshot(d / "out"), before);

  // --resume of another sweep (a grown grid) or another shard is refused too.
  const Sweep grown = loadSweep(writeSweep(d, tinySweep({{"car.motor.tau_s", {0.05, 0.1, 0.2}}}), "grown.json"));
  auto o = quietRun(d / "out", 2);
  o.resume = true;
  EXPECT_THROW(runSweep(grown, o), core::ConfigError);
  EXPECT_EQ(snapshot(d / "out"), before);
  o.shard = parseShard("0/2");
  EXPECT_THROW(runSweep(s, o), core::ConfigError);
  EXPECT_EQ(snapshot(d / "out"), before);

  // Any other non-empty folder is refused as well.
  fs::create_directories(d / "other");
  writeFile(d / "other" / "notes.txt", "mine");
  EXPECT_THROW(runSweep(s, quietRun(d / "other", 1)), core::ConfigError);
  EXPECT_EQ(readFile(d / "other" / "notes.txt"), "mine");
  EXPECT_EQ(snapshot(d / "other").size(), 1u);

  o.shard.reset();
  {
    // A second sweep cannot write a folder that a running one holds.
    CasesFile running((d / "out" / "cases.jsonl").string());
    EXPECT_THROW(runSweep(s, o), core::ConfigError);
  }
  EXPECT_EQ(snapshot(d / "out"), before);

  // Resuming a finished sweep runs nothing and keeps every case line.
  const std::string lines = readFile(d / "out" / "cases.jsonl");
  const auto r = runSweep(s, o);
  EXPECT_EQ(r.ran, 0u);
  EXPECT_EQ(r.resumed, 2u);
  EXPECT_EQ(readFile(d / "out" / "cases.jsonl"), lines);
}

TEST(SweepRun, ResumeCutsAPartialLineAndRunsOnlyWhatIsMissing) {
  const auto d = freshDir("resume_partial");
  Json j = tinySweep({{"car.motor.tau_s", {0.05, 0.1, 0.15}}});
  j["seeds"] = {1, 2};
  const Sweep s = loadSweep(writeSweep(d, j));
  runSweep(s, quietRun(d / "whole", 2));
  const auto whole = casesById(d / "whole");
  ASSERT_EQ(whole.size(), 6u);

  // A sweep killed after two cases, in the middle of writing the third.
  fs::create_directories(d / "killed");
  fs::copy_file(d / "whole" / "sweep.json", d / "killed" / "sweep.json");
  std::istringstream in(readFile(d / "whole" / "cases.jsonl"));
  std::string l1, l2, l3;
  std::getline(in, l1);
  std::getline(in, l2);
  std::getline(in, l3);
  writeFile(d / "killed" / "cases.jsonl", l1 + "\n" + l2 + "\n" + l3.substr(0, l3.size() / 2));
  auto o = quietRun(d / "killed", 2);
  o.resume = true;
  const auto r = runSweep(s, o);
  EXPECT_EQ(r.resumed, 2u);
  EXPECT_EQ(r.ran, 4u);
  EXPECT_EQ(completeLines(d / "killed" / "cases.jsonl"), 6u);
  EXPECT_EQ(casesById(d / "killed"), whole);
  EXPECT_EQ(readFile(d / "killed" / "summary.csv"), readFile(d / "whole" / "summary.csv"));
}

TEST(SweepRun, ResumeKeepsOneLinePerCase) {
  const auto d = freshDir("resume_duplicate");
  Json j = tinySweep({{"car.motor.tau_s", {0.05, 0.1, 0.15}}});
  const Sweep s = loadSweep(writeSweep(d, j));
  runSweep(s, quietRun(d / "whole", 2));
  const auto whole = casesById(d / "whole");

  // One case recorded twice (a second sweep that ran it, a hand edit), another still missing.
  fs::create_directories(d / "dup");
  fs::copy_file(d / "whole" / "sweep.json", d / "dup" / "sweep.json");
  std::istringstream in(readFile(d / "whole" / "cases.jsonl"));
  std::string l1, l2;
  std::getline(in, l1);
  std::getline(in, l2);
  writeFile(d / "dup" / "cases.jsonl", l1 + "\n" + l2 + "\n" + l1 + "\n");
  auto o = quietRun(d / "dup", 1);
  o.resume = true;
  const auto r = runSweep(s, o);
  EXPECT_EQ(r.duplicates_dropped, 1u);
  EXPECT_EQ(r.ran, 1u);
  EXPECT_EQ(completeLines(d / "dup" / "cases.jsonl"), 3u) << "one line per case, the appended one included";
  EXPECT_EQ(casesById(d / "dup"), whole);
  // Resuming again changes nothing: the folder is clean.
  EXPECT_EQ(runSweep(s, o).duplicates_dropped, 0u);
}

// ---------------------------------------------------------------------------------------------
// Shards and merge

TEST(SweepMerge, AllShardsEqualTheWholeSweep) {
  const auto d = freshDir("merge");
  Json j = tinySweep({{"car.motor.tau_s", {0.05, 0.1, 0.15}}, {"controller.type", {"pure_pursuit", "pid"}}});
  const Sweep s = loadSweep(writeSweep(d, j));
  runSweep(s, quietRun(d / "whole", 2));
  std::vector<std::string> shards;
  for (int k = 0; k < 3; ++k) {
    auto o = quietRun(d / fmt::format("shard{}", k), 1);
    o.shard = Shard{k, 3};
    const auto r = runSweep(s, o);
    EXPECT_EQ(r.total, 2u);
    const Json meta = core::loadJsonFile((d / fmt::format("shard{}", k) / "sweep.json").string());
    EXPECT_EQ(meta["shard"], fmt::format("{}/3", k));
    EXPECT_EQ(meta["total"], 2);
    EXPECT_EQ(meta["sweep_total"], 6);
    EXPECT_EQ(meta["commit"], scenario::commitId()) << "sweep.json records the commit carbench was built from";
    shards.push_back((d / fmt::format("shard{}", k)).string());
  }
  // Given twice, a shard's cases are de-duplicated.
  const auto r = mergeSweepFolders({shards[2], shards[0], shards[1], shards[0]}, (d / "merged").string());
  EXPECT_TRUE(r.complete());
  EXPECT_EQ(r.recorded, 6u);
  EXPECT_EQ(r.duplicates, 2u);
  EXPECT_TRUE(r.missing.empty());
  EXPECT_EQ(casesById(d / "merged"), casesById(d / "whole"));
  EXPECT_EQ(readFile(d / "merged" / "summary.csv"), readFile(d / "whole" / "summary.csv"));
  EXPECT_EQ(sweepJsonWithoutTiming(d / "merged"), sweepJsonWithoutTiming(d / "whole"));
  EXPECT_EQ(loadResultsFolder((d / "merged").string()).cases.size(), 6u);

  // Missing shards are reported.
  const auto partial = mergeSweepFolders({shards[0], shards[2]}, (d / "partial").string());
  EXPECT_FALSE(partial.complete());
  EXPECT_EQ(partial.recorded, 4u);
  EXPECT_EQ(partial.missing_shards, std::vector<std::string>{"1/3"});
  EXPECT_EQ(core::loadJsonFile((d / "partial" / "sweep.json").string())["sweep_total"], 6);
}

TEST(SweepMerge, ReplaceRewritesAnEarlierMergeOnly) {
  const auto d = freshDir("merge_replace");
  const Sweep s = loadSweep(writeSweep(d, tinySweep({{"car.motor.tau_s", {0.05, 0.1, 0.15, 0.2}}})));
  std::vector<std::string> shards;
  for (int k = 0; k < 2; ++k) {
    auto o = quietRun(d / fmt::format("shard{}", k), 1);
    o.shard = Shard{k, 2};
    runSweep(s, o);
    shards.push_back((d / fmt::format("shard{}", k)).string());
  }
  const std::string out = (d / "merged").string();
  EXPECT_FALSE(mergeSweepFolders({shards[0]}, out).complete());
  // Without --replace the earlier (partial) merge is kept; with it, the merge is redone.
  EXPECT_THROW(mergeSweepFolders(shards, out), core::ConfigError);
  const auto again = mergeSweepFolders(shards, out, true);
  EXPECT_TRUE(again.complete());
  EXPECT_EQ(casesById(out).size(), 4u);
  // Not over a shard (a sweep folder with "shard": "K/N"), an input, or a folder with other files.
  EXPECT_THROW(mergeSweepFolders({shards[0]}, shards[1], true), core::ConfigError);
  EXPECT_THROW(mergeSweepFolders({shards[0], out}, out, true), core::ConfigError);
  writeFile(d / "merged" / "notes.txt", "mine");
  EXPECT_THROW(mergeSweepFolders(shards, out, true), core::ConfigError);
  EXPECT_EQ(readFile(d / "merged" / "notes.txt"), "mine");
}

TEST(SweepMerge, RefusesDifferentSweepsInconsistentShardsAndExistingOutput) {
  const auto d = freshDir("merge_bad");
  const Sweep a = loadSweep(writeSweep(d, tinySweep({{"car.motor.tau_s", {0.05, 0.1}}}), "a.json"));
  const Sweep b = loadSweep(writeSweep(d, tinySweep({{"car.motor.tau_s", {0.05, 0.2}}}), "b.json"));
  for (int k = 0; k < 2; ++k) {
    auto o = quietRun(d / fmt::format("a{}", k), 1);
    o.shard = Shard{k, 2};
    runSweep(a, o);
    o = quietRun(d / fmt::format("b{}", k), 1);
    o.shard = Shard{k, 2};
    runSweep(b, o);
  }
  const auto a0 = (d / "a0").string(), a1 = (d / "a1").string(), b1 = (d / "b1").string();
  EXPECT_THROW(mergeSweepFolders({a0, b1}, (d / "m1").string()), core::ConfigError);
  EXPECT_FALSE(fs::exists(d / "m1")) << "nothing written";

  // The same case with another result in two folders.
  fs::copy(a1, d / "a1_copy");
  std::string text = readFile(d / "a1_copy" / "cases.jsonl");
  const auto pos = text.find("\"lateral_rms_m\":");
  ASSERT_NE(pos, std::string::npos);
  text.insert(pos + 16, "1");  // a different number
  writeFile(d / "a1_copy" / "cases.jsonl", text);
  EXPECT_THROW(mergeSweepFolders({a0, a1, (d / "a1_copy").string()}, (d / "m2").string()), core::ConfigError);
  EXPECT_FALSE(fs::exists(d / "m2"));

  // An existing, non-empty output folder.
  fs::create_directories(d / "m3");
  writeFile(d / "m3" / "keep.txt", "keep");
  EXPECT_THROW(mergeSweepFolders({a0, a1}, (d / "m3").string()), core::ConfigError);
  EXPECT_EQ(snapshot(d / "m3"), (std::map<std::string, std::string>{{"keep.txt", "keep"}}));

  // Not a sweep folder.
  EXPECT_THROW(mergeSweepFolders({a0, (d / "m3").string()}, (d / "m4").string()), core::ConfigError);
}

// ---------------------------------------------------------------------------------------------
// The command line, as a user runs it

TEST(SweepCli, KilledSweepResumesWithoutLosingOrDuplicatingCases) {
  REQUIRE_CARBENCH(carbench);
  const auto d = freshDir("cli_kill");
  Json j = tinySweep({{"car.motor.tau_s", {0.04, 0.06, 0.08, 0.1, 0.12}}, {"controller.type", {"pure_pursuit", "pid"}}});
  const std::string file = writeSweep(d, j);
  std::string out;
  ASSERT_EQ(shell(quote(carbench) + " sweep " + quote(file) + " -j 2 --quiet --out " + quote((d / "whole").string()), &out), 0) << out;

  const fs::path killed = d / "killed";
  const pid_t pid = spawn({carbench, "sweep", file, "-j", "1", "--out", killed.string()}, d / "killed.log");
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (completeLines(killed / "cases.jsonl") < 1 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the sweep finished before it could be killed";
  const std::size_t before = completeLines(killed / "cases.jsonl");
  EXPECT_GE(before, 1u);
  EXPECT_LT(before, 10u);
  EXPECT_TRUE(fs::exists(killed / "sweep.json")) << "written at the start";
  EXPECT_FALSE(fs::exists(killed / "summary.csv")) << "written at the end";

  // Without --resume the folder is refused, untouched.
  const auto snap = snapshot(killed);
  EXPECT_EQ(shell(quote(carbench) + " sweep " + quote(file) + " --out " + quote(killed.string()), &out), 2);
  EXPECT_NE(out.find("--resume"), std::string::npos) << out;
  EXPECT_EQ(snapshot(killed), snap);

  ASSERT_EQ(shell(quote(carbench) + " sweep " + quote(file) + " -j 2 --resume --out " + quote(killed.string()), &out), 0) << out;
  EXPECT_NE(out.find(fmt::format("{} resumed", before)), std::string::npos) << out;
  EXPECT_EQ(completeLines(killed / "cases.jsonl"), 10u);
  EXPECT_EQ(casesById(killed), casesById(d / "whole"));
  EXPECT_EQ(readFile(killed / "summary.csv"), readFile(d / "whole" / "summary.csv"));
}

TEST(SweepCli, GnuParallelShardsThenMerge) {
  REQUIRE_CARBENCH(carbench);
  if (shell("command -v parallel") != 0) GTEST_SKIP() << "GNU parallel is not installed (scripts/install-deps.sh)";
  const auto d = freshDir("cli_parallel");
  Json j = tinySweep({{"car.motor.tau_s", {0.05, 0.1, 0.15}}, {"controller.type", {"pure_pursuit", "stanley"}}});
  const std::string file = writeSweep(d, j);
  std::string out;
  ASSERT_EQ(shell(quote(carbench) + " sweep " + quote(file) + " --quiet --out " + quote((d / "whole").string()), &out), 0) << out;
  const std::string cmd = "cd " + quote(d.string()) + " && parallel --will-cite -j 3 " + quote(carbench) + " sweep " +
                          quote(file) + " --shard {}/3 -j 1 --quiet --out out/{} ::: 0 1 2";
  ASSERT_EQ(shell(cmd, &out), 0) << cmd << "\n" << out;
  ASSERT_EQ(shell("cd " + quote(d.string()) + " && " + quote(carbench) + " merge out/0 out/1 out/2 --out merged", &out), 0) << out;
  EXPECT_NE(out.find("6 of 6 cases"), std::string::npos) << out;
  EXPECT_EQ(casesById(d / "merged"), casesById(d / "whole"));
  EXPECT_EQ(readFile(d / "merged" / "summary.csv"), readFile(d / "whole" / "summary.csv"));
  EXPECT_EQ(sweepJsonWithoutTiming(d / "merged"), sweepJsonWithoutTiming(d / "whole"));

  // A merge that misses a shard says so, and exits 1.
  EXPECT_EQ(shell("cd " + quote(d.string()) + " && " + quote(carbench) + " merge out/0 out/2 --out partial", &out), 1);
  EXPECT_NE(out.find("1/3"), std::string::npos) << out;
}

TEST(SweepCli, BadInputExitsTwoAndWritesNothing) {
  REQUIRE_CARBENCH(carbench);
  const auto d = freshDir("cli_bad");
  std::string out;
  const std::string bad = writeSweep(d, tinySweep({{"controller.lookahed_gain", {0.3}}}), "bad.json");
  EXPECT_EQ(shell(quote(carbench) + " sweep " + quote(bad) + " --out " + quote((d / "o1").string()), &out), 2);
  EXPECT_NE(out.find("lookahed_gain"), std::string::npos) << out;
  EXPECT_NE(out.find("bad.json"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(d / "o1"));

  writeFile(d / "malformed.json", "{\"grid\": [1, 2");
  EXPECT_EQ(shell(quote(carbench) + " sweep " + quote((d / "malformed.json").string()) + " --out " + quote((d / "o2").string()), &out), 2);
  EXPECT_NE(out.find("malformed.json"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(d / "o2"));

  const std::string good = writeSweep(d, tinySweep({{"car.motor.tau_s", {0.05, 0.1}}}), "good.json");
  EXPECT_EQ(shell(quote(carbench) + " sweep " + quote(good) + " --shard 2/2 --out " + quote((d / "o3").string()), &out), 2);
  EXPECT_FALSE(fs::exists(d / "o3"));
  EXPECT_EQ(shell(quote(carbench) + " sweep " + quote(good) + " --list", &out), 0);
  EXPECT_NE(out.find("2 cases"), std::string::npos) << out;

  const std::string other = writeSweep(d, tinySweep({{"car.motor.tau_s", {0.07}}}), "other.json");
  ASSERT_EQ(shell(quote(carbench) + " sweep " + quote(good) + " --quiet --out " + quote((d / "g").string()), &out), 0) << out;
  ASSERT_EQ(shell(quote(carbench) + " sweep " + quote(other) + " --quiet --out " + quote((d / "x").string()), &out), 0) << out;
  EXPECT_EQ(shell(quote(carbench) + " merge " + quote((d / "g").string()) + " " + quote((d / "x").string()) + " --out " +
                      quote((d / "m").string()),
                  &out),
            2);
  EXPECT_NE(out.find("not of the same sweep"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(d / "m"));
  const auto snap = snapshot(d / "g");
  EXPECT_EQ(shell(quote(carbench) + " sweep " + quote(other) + " --resume --out " + quote((d / "g").string()), &out), 2);
  EXPECT_NE(out.find("different sweep"), std::string::npos) << out;
  EXPECT_EQ(snapshot(d / "g"), snap);
}

}  // namespace
}  // namespace carbench::batch
