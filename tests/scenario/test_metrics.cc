// Metrics on hand-made runs: known offsets, yaw across +-pi, constant curvature, progress on a
// figure eight.
#include <gtest/gtest.h>

#include <cmath>

#include "core/angles.h"
#include "scenario/metrics.h"
#include "sim/contact_counter.h"

namespace carbench::scenario {
namespace {

core::Path straightPath(double length, double ds = 0.05) {
  core::Path p;
  for (double s = 0; s <= length + 1e-9; s += ds) p.points.push_back({s, 0.0, 0.0, s, 0.0, 0.4, s / 0.4});
  return p;
}

core::Path circlePath(double radius, double turns, double ds = 0.05) {
  core::Path p;
  const double length = 2 * core::kPi * radius * turns;
  for (double s = 0; s <= length + 1e-9; s += ds) {
    const double a = s / radius;
    p.points.push_back({radius * std::sin(a), radius * (1 - std::cos(a)), core::wrapAngle(a), s, 1.0 / radius, 0.4, s / 0.4});
  }
  return p;
}

Sample at(double t, double x, double y, double yaw, double cmd_v = 0.4, double cmd_omega = 0.0) {
  Sample s;
  s.t = t;
  s.truth = {x, y, yaw};
  s.truth_q = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  s.estimate = s.truth;
  s.cmd_v = cmd_v;
  s.cmd_omega = cmd_omega;
  return s;
}

TEST(Metrics, KnownOffsetGivesThatLateralRms) {
  const auto path = straightPath(5.0);
  std::vector<Sample> samples;
  for (int i = 0; i < 100; ++i) samples.push_back(at(i * 0.02, 0.03 + i * 0.04, 0.05, 0.0));
  const auto m = computeMetrics(path, samples, {}, ScoringParams{});
  EXPECT_NEAR(m.at("lateral_rms_m"), 0.05, 1e-9);
  EXPECT_NEAR(m.at("lateral_max_m"), 0.05, 1e-9);
  EXPECT_NEAR(m.at("yaw_rms_rad"), 0.0, 1e-9);
  EXPECT_NEAR(m.at("est_position_rms_m"), 0.0, 1e-12);
}

TEST(Metrics, LateralIsSignedAndUsesSegmentsNotVertices) {
  // A coarse path (1 m between vertices): a point between vertices projects onto the segment.
  core::Path path = straightPath(3.0, 1.0);
  PathFollower f(path, 10, 10);
  const auto e = f.errors(at(0, 1.5, -0.02, 0.0));
  EXPECT_NEAR(e.lateral, -0.02, 1e-12) << "right of the path is negative";
  EXPECT_NEAR(e.s, 1.5, 1e-12);
  const auto l = f.errors(at(0, 1.6, 0.03, 0.0));
  EXPECT_NEAR(l.lateral, 0.03, 1e-12);
}

TEST(Metrics, YawErrorAcrossPiIsSmall) {
  // Path heading +pi - 0.01, car heading -pi + 0.01: 0.02 rad apart, not 2 pi - 0.02.
  core::Path path;
  for (int i = 0; i < 20; ++i) path.points.push_back({-0.05 * i, 0.0, core::kPi - 0.01, 0.05 * i, 0, 0.4, 0});
  std::vector<Sample> samples{at(0, -0.3, 0.0, -core::kPi + 0.01)};
  const auto m = computeMetrics(path, samples, {}, ScoringParams{});
  EXPECT_NEAR(m.at("yaw_max_rad"), 0.02, 1e-9);
  EXPECT_NEAR(quaternionAngle(Eigen::Quaterniond(Eigen::AngleAxisd(core::kPi - 0.01, Eigen::Vector3d::UnitZ())),
                              Eigen::Quaterniond(Eigen::AngleAxisd(-core::kPi + 0.01, Eigen::Vector3d::UnitZ()))),
              0.02, 1e-9);
}

TEST(Metrics, ConstantCurvatureReferenceHasNoJitterExcess) {
  const double r = 1.0, v = 0.4;
  const auto path = circlePath(r, 1.0);
  std::vector<Sample> samples;
  std::vector<CommandSample> cmds;
  for (int i = 0; i < 200; ++i) {
    const double t = i * 0.02, a = v * t / r;
    samples.push_back(at(t, r * std::sin(a), r * (1 - std::cos(a)), core::wrapAngle(a), v, v / r));
    cmds.push_back({t, v, v / r});
  }
  const auto m = computeMetrics(path, samples, cmds, ScoringParams{});
  EXPECT_NEAR(m.at("cmd_jitter_std_rad_s"), 0.0, 1e-12);
  EXPECT_NEAR(m.at("cmd_jitter_excess_rad_s"), 0.0, 1e-3);
  EXPECT_NEAR(m.at("cmd_rate_rms_rad_s2"), 0.0, 1e-12);
  EXPECT_LT(m.at("lateral_rms_m"), 1e-3);
}

TEST(Metrics, JitterAndCommandRate) {
  const auto path = straightPath(5.0);
  std::vector<Sample> samples;
  std::vector<CommandSample> cmds;
  for (int i = 0; i < 100; ++i) {
    const double w = (i % 2 == 0) ? 0.1 : -0.1;  // +-0.1 rad/s alternating at 50 Hz
    samples.push_back(at(i * 0.02, i * 0.008, 0.0, 0.0, 0.4, w));
    cmds.push_back({i * 0.02, 0.4, w});
  }
  const auto m = computeMetrics(path, samples, cmds, ScoringParams{});
  EXPECT_NEAR(m.at("cmd_jitter_std_rad_s"), 0.1, 1e-9);
  EXPECT_NEAR(m.at("cmd_rate_rms_rad_s2"), 0.2 / 0.02, 1e-6);
}

TEST(Metrics, FigureEightProgressDoesNotJumpBranches) {
  // Two tangent circles crossing at the origin; a car at the crossing on the second loop must
  // project onto the second loop (its progress), not back onto the first.
  core::Path path;
  const double r = 1.0, ds = 0.02;
  const double loop = 2 * core::kPi * r;
  for (double s = 0; s <= 2 * loop + 1e-9; s += ds) {
    const bool first = s < loop;
    const double a = (first ? s : s - loop) / r;
    const double sign = first ? 1.0 : -1.0;
    path.points.push_back({r * std::sin(a), sign * r * (1 - std::cos(a)), core::wrapAngle(sign * a), s, sign / r, 0.4, s / 0.4});
  }
  std::vector<Sample> samples;
  // Walk the true path with a 1 cm offset to the left.
  for (std::size_t i = 0; i < path.points.size(); i += 5) {
    const auto& p = path.points[i];
    samples.push_back(at(p.t, p.x - 0.01 * std::sin(p.yaw), p.y + 0.01 * std::cos(p.yaw), p.yaw));
  }
  std::vector<SampleErrors> per;
  const auto m = computeMetrics(path, samples, {}, ScoringParams{}, &per);
  EXPECT_NEAR(m.at("lateral_rms_m"), 0.01, 1e-3);
  for (std::size_t i = 1; i < per.size(); ++i) EXPECT_GE(per[i].s, per[i - 1].s - 1e-9) << "progress went backwards at " << i;
  EXPECT_NEAR(m.at("progress_m"), path.length(), 0.2);
}

TEST(Metrics, CompletionCollisionsAndSaturation) {
  const auto path = straightPath(1.0);
  std::vector<Sample> samples;
  for (int i = 0; i <= 50; ++i) {
    Sample s = at(i * 0.05, i * 0.02, 0.0, 0.0);
    s.saturated = i < 10;
    s.obstacle_contacts = (i >= 20 && i < 25) || (i >= 30 && i < 32) ? 1 : 0;
    samples.push_back(s);
  }
  const auto m = computeMetrics(path, samples, {}, ScoringParams{});
  EXPECT_EQ(m.at("completed"), 1.0);
  EXPECT_EQ(m.at("collisions"), 2.0);
  EXPECT_NEAR(m.at("saturation_fraction"), 10.0 / 51.0, 1e-12);
  EXPECT_NEAR(m.at("duration_s"), 2.5, 1e-12);
  std::vector<Sample> short_run(samples.begin(), samples.begin() + 20);
  EXPECT_EQ(computeMetrics(path, short_run, {}, ScoringParams{}).at("completed"), 0.0);
}

// Contacts checked at the physics rate (sim::ContactCounter, read by the scorer at 50 Hz): a
// contact of one physics step between two samples is a collision; two in one sample period are two.
TEST(Metrics, ContactsShorterThanASamplePeriodAreCollisions) {
  sim::ContactCounter counter;
  const auto path = straightPath(1.0);
  std::vector<Sample> samples;
  for (int i = 0; i <= 50; ++i) {
    for (int step = 0; step < 40; ++step) {  // 40 physics steps of 0.5 ms per 20 ms sample
      const bool brief = i == 10 && step == 7;                       // 0.5 ms, between two samples
      const bool twice = i == 20 && (step == 3 || step == 30);       // two within one period
      const bool lasting = i >= 30 && i < 35;                        // 100 ms across samples
      counter.record(brief || twice || lasting ? 1 : 0);
    }
    Sample s = at(i * 0.02, i * 0.02, 0.0, 0.0);
    const auto c = counter.take();
    s.obstacle_contacts = c.peak;
    s.contact_starts = c.starts;
    samples.push_back(s);
  }
  EXPECT_EQ(samples[10].obstacle_contacts, 1) << "the brief contact is seen by the sample after it";
  EXPECT_EQ(samples[11].obstacle_contacts, 0);
  EXPECT_EQ(samples[20].contact_starts, 2);
  EXPECT_EQ(samples[31].contact_starts, 0) << "an ongoing contact does not start again";
  EXPECT_EQ(samples[31].obstacle_contacts, 1);
  EXPECT_EQ(computeMetrics(path, samples, {}, ScoringParams{}).at("collisions"), 4.0);
}

TEST(Metrics, EveryNamedMetricIsProduced) {
  const auto m = computeMetrics(straightPath(1.0), {at(0, 0, 0, 0)}, {}, ScoringParams{});
  for (const auto& name : metricNames()) {
    if (name == "cmd_dropped_fraction" || name == "cmd_age_mean_s") continue;  // the runner's
    EXPECT_TRUE(m.contains(name)) << name;
  }
  EXPECT_EQ(m.size(), metricNames().size() - 2);
}

}  // namespace
}  // namespace carbench::scenario
