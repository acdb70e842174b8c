// carbench tune: the optimiser on synthetic objectives with known optima, the bounds from the
// parameter table, and a short real tuning that gives the same result on one and two workers.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "batch/sweep.h"
#include "batch/tune.h"
#include "core/error.h"
#include "scenario/scenario.h"
#include "support/config_error.h"

namespace carbench::batch {
namespace {

namespace fs = std::filesystem;

std::string dataPath(const std::string& rel) { return (fs::path(CARBENCH_TEST_DATA_DIR) / rel).string(); }

TEST(Minimize, FindsTheKnownOptimumOfAQuadratic) {
  for (const char* algo : {"neldermead", "sbplx", "bobyqa", "cobyla"}) {
    int calls = 0;
    const auto f = [&](const std::vector<double>& x) {
      ++calls;
      return (x[0] - 0.3) * (x[0] - 0.3) + 4.0 * (x[1] + 0.6) * (x[1] + 0.6) + 1.0;
    };
    MinimizeOptions o;
    o.algorithm = algo;
    o.budget = 300;
    o.xtol_rel = 1e-8;
    const auto r = minimizeBounded({-1.0, -1.0}, {1.0, 1.0}, {0.9, 0.9}, f, o);
    EXPECT_NEAR(r.x[0], 0.3, 1e-3) << algo;
    EXPECT_NEAR(r.x[1], -0.6, 1e-3) << algo;
    EXPECT_NEAR(r.f, 1.0, 1e-5) << algo;
    EXPECT_LE(calls, 300) << algo;
    EXPECT_EQ(r.evaluations, calls) << algo;
  }
}

TEST(Minimize, RespectsBoundsAndBudget) {
  int calls = 0;
  // The unconstrained optimum (x = 2) lies outside the box: the search ends on the bound.
  const auto r = minimizeBounded({-1.0}, {1.0}, {0.0}, [&](const std::vector<double>& x) {
    ++calls;
    EXPECT_GE(x[0], -1.0);
    EXPECT_LE(x[0], 1.0);
    return (x[0] - 2.0) * (x[0] - 2.0);
  }, {.algorithm = "neldermead", .budget = 60});
  EXPECT_NEAR(r.x[0], 1.0, 1e-3);
  EXPECT_LE(calls, 60);
  // A budget of 5 means 5 evaluations at most.
  calls = 0;
  minimizeBounded({-1.0, -1.0}, {1.0, 1.0}, {0.0, 0.0}, [&](const std::vector<double>& x) {
    ++calls;
    return x[0] * x[0] + x[1] * x[1] + 1.0;
  }, {.algorithm = "sbplx", .budget = 5});
  EXPECT_LE(calls, 5);
  EXPECT_THROW(minimizeBounded({0.0}, {1.0}, {0.5}, [](const std::vector<double>&) { return 0.0; }, {.algorithm = "magic"}),
               core::ConfigError);
}

// No point is evaluated twice: NLopt's Nelder-Mead asks for its start point again as the first
// vertex of its simplex, which wasted one of 8 evaluations of a tuning.
TEST(Minimize, NeverEvaluatesAPointTwice) {
  for (const char* algo : {"neldermead", "sbplx", "bobyqa", "cobyla"}) {
    for (const std::vector<double>& x0 : {std::vector<double>{0.5}, std::vector<double>{0.2, 0.7}}) {
      std::vector<std::vector<double>> seen;
      const auto f = [&](const std::vector<double>& x) {
        EXPECT_EQ(std::count(seen.begin(), seen.end(), x), 0) << algo << " asked for a point twice at evaluation " << seen.size();
        seen.push_back(x);
        double s = 1.0;
        for (double v : x) s += (v - 0.31) * (v - 0.31);
        return s;
      };
      const std::vector<double> lo(x0.size(), 0.0), hi(x0.size(), 1.0);
      const auto r = minimizeBounded(lo, hi, x0, f, {.algorithm = algo, .budget = 8});
      EXPECT_EQ(r.evaluations, static_cast<int>(seen.size())) << algo;
      EXPECT_EQ(seen.front(), x0) << algo;  // the start is the first evaluation
      EXPECT_EQ(r.evaluations, 8) << algo << ": the whole budget goes to distinct points";
    }
  }
}

TEST(Minimize, PassesExceptionsThrough) {
  EXPECT_THROW(minimizeBounded({0.0}, {1.0}, {0.5}, [](const std::vector<double>&) -> double { throw core::ConfigError("boom"); }, {}),
               core::ConfigError);
}

TuneOptions shortTune() {
  TuneOptions o;
  o.scenarios = {dataPath("scenarios/standard_track.json")};
  o.sets = {"duration_s=3", "controller.lookahead.mode=\"gain\""};
  o.params = {"controller.lookahead_gain=0.3:1.2"};
  o.seeds = {1, 2};
  o.search.budget = 4;
  return o;
}

TEST(Tune, BoundsComeFromTheParameterTable) {
  TuneOptions o = shortTune();
  o.params = {"controller.lookahead_gain", "car.motor.tau_s=0.05:0.1"};
  const auto p = resolveTuneParams(o);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].bounds_from, "documented");
  EXPECT_DOUBLE_EQ(p[0].lo, 0.0);  // controller.pure_pursuit.lookahead_gain: [0, 10] s
  EXPECT_DOUBLE_EQ(p[0].hi, 10.0);
  EXPECT_DOUBLE_EQ(p[0].start, 0.5);
  EXPECT_EQ(p[1].bounds_from, "given");
  EXPECT_DOUBLE_EQ(p[1].start, 0.08);

  auto errorOf = [&](std::vector<std::string> params) {
    TuneOptions bad = shortTune();
    bad.params = std::move(params);
    return test_support::errorOf([&] { resolveTuneParams(bad); });
  };
  EXPECT_NE(errorOf({"controller.lookahed_gain"}).find("controller.lookahed_gain"), std::string::npos);
  EXPECT_NE(errorOf({"controller.lookahead_speed"}).find("only numbers"), std::string::npos);
  EXPECT_NE(errorOf({"controller.lookahead_gain=1:0.5"}).find("empty range"), std::string::npos);
  EXPECT_NE(errorOf({"controller.lookahead_gain=0.1:x"}).find("not a number"), std::string::npos);
  // A range beyond the documented one is refused by the scenario itself, naming the key.
  EXPECT_NE(errorOf({"controller.lookahead_gain=0.1:50"}).find("controller.lookahead_gain"), std::string::npos);
}

TEST(Tune, SameResultOnOneAndTwoWorkersAndARunnableBestFile) {
  const fs::path root = fs::temp_directory_path() / fmt::format("carbench_tune_{}", getpid());
  fs::remove_all(root);
  TuneOptions a = shortTune(), b = shortTune();
  a.jobs = 1;
  a.out = (root / "j1").string();
  b.jobs = 2;
  b.out = (root / "j2").string();
  const TuneReport ra = runTune(a), rb = runTune(b);
  ASSERT_EQ(ra.evaluations.size(), rb.evaluations.size());
  ASSERT_GE(ra.evaluations.size(), 2u);
  for (std::size_t i = 0; i < ra.evaluations.size(); ++i) {
    EXPECT_EQ(ra.evaluations[i].params, rb.evaluations[i].params) << i;
    EXPECT_EQ(ra.evaluations[i].objective, rb.evaluations[i].objective) << i;  // bit-identical
  }
  EXPECT_EQ(ra.best, rb.best);
  EXPECT_EQ(ra.evaluations[0].params["controller.lookahead_gain"].get<double>(), 0.5);  // the start
  for (const char* f : {"tune.json", "evaluations.csv", "best.json"}) EXPECT_TRUE(fs::is_regular_file(root / "j1" / f)) << f;
  // best.json is a suite whose one entry carries the best value as an override.
  const auto suite = scenario::loadSuite((root / "j1" / "best.json").string());
  ASSERT_EQ(suite.entries.size(), 1u);
  const auto sc = scenario::loadScenario(suite.entries[0].file, suite.entries[0].overrides);
  EXPECT_DOUBLE_EQ(sc.resolved["controller"]["lookahead_gain"].get<double>(),
                   ra.evaluations[ra.best].params["controller.lookahead_gain"].get<double>());
  EXPECT_DOUBLE_EQ(sc.duration_s, 3.0);
  // No point is run twice (the start was evaluated twice before), and best.json reruns the tuned
  // seeds: it is a league of one entry and seeds 1, 2.
  for (std::size_t i = 0; i < ra.evaluations.size(); ++i) {
    for (std::size_t k = 0; k < i; ++k) EXPECT_NE(ra.evaluations[i].params, ra.evaluations[k].params) << i << " repeats " << k;
  }
  EXPECT_EQ(ra.evaluations.size(), 4u);
  EXPECT_TRUE(suite.isLeague());
  const Sweep rerun = loadSweep((root / "j1" / "best.json").string());
  ASSERT_EQ(rerun.cases.size(), 2u);
  EXPECT_EQ(std::min(rerun.cases[0].seed, rerun.cases[1].seed), 1);
  EXPECT_EQ(std::max(rerun.cases[0].seed, rerun.cases[1].seed), 2);
  EXPECT_EQ(bestRerunCommand(a), "carbench sweep " + (root / "j1" / "best.json").string());
  // A folder that holds a tuning is never overwritten.
  EXPECT_THROW(runTune(a), core::ConfigError);
  fs::remove_all(root);
}

}  // namespace
}  // namespace carbench::batch
