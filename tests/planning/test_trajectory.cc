#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/angles.h"
#include "core/error.h"
#include "core/path_geometry.h"
#include "planning/segment_chain.h"
#include "planning/trajectory.h"
#include "support/config_error.h"

namespace carbench::planning {
namespace {

using core::angleDiff;
using core::Json;
using core::kPi;
using core::Path;
using core::Pose2;

Segment line(double length) { return {.type = "line", .length_m = length}; }
Segment arc(double radius, double angle) { return {.type = "arc", .radius_m = radius, .angle_rad = angle}; }
Segment sine(double length, double amplitude, double wavelength) {
  return {.type = "sine", .length_m = length, .amplitude_m = amplitude, .wavelength_m = wavelength};
}

// The standard track: 3 m line, quarter circle of radius 2 m to the left, one sine period.
std::vector<Segment> standardTrack() { return {line(3.0), arc(2.0, kPi / 2), sine(1.0, 0.05, 1.0)}; }

// A reference for y = A sin(2 pi x / L) that shares no code with the implementation: a fine
// Simpson table of the arc length sigma(x), inverted by bisection and one Newton step.
class ReferenceSine {
 public:
  ReferenceSine(double amplitude, double wavelength, double x_max)
      : a_(amplitude), k_(2.0 * kPi / wavelength), dx_(1e-4) {
    const auto n = static_cast<std::size_t>(std::ceil(x_max / dx_)) + 1;
    sigma_.resize(n + 1, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      const double x0 = i * dx_;
      sigma_[i + 1] = sigma_[i] + dx_ / 6.0 * (stretch(x0) + 4.0 * stretch(x0 + 0.5 * dx_) + stretch(x0 + dx_));
    }
  }
  double arcLength(double x) const {
    const auto i = static_cast<std::size_t>(x / dx_);
    const double x0 = i * dx_, h = x - x0;
    return sigma_[i] + h / 6.0 * (stretch(x0) + 4.0 * stretch(x0 + 0.5 * h) + stretch(x));
  }
  double xAt(double sigma) const {
    const auto it = std::upper_bound(sigma_.begin(), sigma_.end(), sigma);
    const auto i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, it - sigma_.begin() - 1));
    const double x0 = i * dx_;
    return x0 + (sigma - sigma_[i]) / stretch(x0 + 0.5 * (sigma - sigma_[i]));
  }
  double y(double x) const { return a_ * std::sin(k_ * x); }
  double heading(double x) const { return std::atan(a_ * k_ * std::cos(k_ * x)); }
  double curvature(double x) const {
    const double q = 1.0 + std::pow(a_ * k_ * std::cos(k_ * x), 2);
    return -a_ * k_ * k_ * std::sin(k_ * x) / std::pow(q, 1.5);
  }

 private:
  double stretch(double x) const { return std::hypot(1.0, a_ * k_ * std::cos(k_ * x)); }
  double a_, k_, dx_;
  std::vector<double> sigma_;
};

double maxKappaStep(const Path& path) {
  double m = 0.0;
  for (std::size_t i = 1; i < path.points.size(); ++i) {
    m = std::max(m, std::abs(path.points[i].kappa - path.points[i - 1].kappa));
  }
  return m;
}

// Invariants every generated path satisfies.
void expectWellFormed(const Path& path, double ds) {
  ASSERT_GE(path.points.size(), 2u);
  const auto& p = path.points;
  EXPECT_EQ(p.front().s, 0.0);
  EXPECT_EQ(p.front().t, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_GE(p[i].yaw, -kPi) << i;
    EXPECT_LT(p[i].yaw, kPi) << i;
    EXPECT_GT(p[i].v, 0.0) << i;
    if (i == 0) continue;
    const double step = p[i].s - p[i - 1].s;
    EXPECT_GT(step, 0.0) << i;
    EXPECT_LE(step, ds + 1e-12) << i;
    EXPECT_GT(p[i].t, p[i - 1].t) << "timestamps must increase strictly at " << i;
    // Consecutive samples are one arc-length step apart and the heading follows the chord.
    const double chord = std::hypot(p[i].x - p[i - 1].x, p[i].y - p[i - 1].y);
    EXPECT_LE(chord, step + 1e-9) << i;
    EXPECT_GE(chord, 0.98 * step) << i;
    // The chord runs along the mean heading (up to the sampling error: a fraction of the turn,
    // or of the curvature change times the step), and the heading has no jumps.
    const double dyaw = angleDiff(p[i].yaw, p[i - 1].yaw);
    const double tolerance = 1e-9 + 0.1 * std::abs(dyaw) + 0.5 * step * std::abs(p[i].kappa - p[i - 1].kappa);
    const double chord_yaw = std::atan2(p[i].y - p[i - 1].y, p[i].x - p[i - 1].x);
    EXPECT_NEAR(angleDiff(chord_yaw, p[i - 1].yaw + 0.5 * dyaw), 0.0, tolerance) << i;
    EXPECT_LT(std::abs(dyaw), 0.5) << i;
  }
}

// ---------------------------------------------------------------------------------------------
// Segments.

TEST(Segments, LineOf3mHas61PointsEveryDsWithZeroCurvatureAndConstantSpeed) {
  const TrajectoryParams params;
  const Path path = generateFromSegments({1.0, 2.0, 0.0}, {line(3.0)}, params);
  expectWellFormed(path, params.ds_m);
  ASSERT_EQ(path.points.size(), 61u);
  EXPECT_DOUBLE_EQ(path.length(), 3.0);
  for (std::size_t i = 0; i < path.points.size(); ++i) {
    const auto& p = path.points[i];
    EXPECT_NEAR(p.s, 0.05 * i, 1e-12);
    EXPECT_NEAR(p.x, 1.0 + p.s, 1e-12);
    EXPECT_NEAR(p.y, 2.0, 1e-12);
    EXPECT_EQ(p.yaw, 0.0);
    EXPECT_EQ(p.kappa, 0.0);
    EXPECT_DOUBLE_EQ(p.v, 0.4);
    EXPECT_NEAR(p.t, p.s / 0.4, 1e-12);
  }
  EXPECT_NEAR(path.duration(), 7.5, 1e-12);
}

TEST(Segments, SpacingIsUniformAndAtMostDsWhenTheLengthIsNotAMultiple) {
  const Path path = generateFromSegments({}, {line(1.01)}, TrajectoryParams{});
  ASSERT_EQ(path.points.size(), 22u);  // 21 steps of 1.01 / 21 = 0.0481 m
  for (std::size_t i = 1; i < path.points.size(); ++i) {
    EXPECT_NEAR(path.points[i].s - path.points[i - 1].s, 1.01 / 21, 1e-12);
  }
  EXPECT_EQ(path.points.back().s, 1.01);
}

TEST(Segments, ArcOfRadius2EndsAtItsExactEndPoint) {
  const TrajectoryParams params;
  const Path path = generateFromSegments({}, {arc(2.0, kPi / 2)}, params);
  expectWellFormed(path, params.ds_m);
  EXPECT_NEAR(path.length(), kPi, 1e-12);
  // A single arc has no junction, so nothing is smoothed: it is the exact circle.
  for (const auto& p : path.points) {
    EXPECT_NEAR(std::hypot(p.x, p.y - 2.0), 2.0, 1e-9);
    EXPECT_NEAR(p.kappa, 0.5, 1e-12);
  }
  const auto& end = path.points.back();
  EXPECT_NEAR(end.x, 2.0, 1e-9);
  EXPECT_NEAR(end.y, 2.0, 1e-9);
  EXPECT_NEAR(end.yaw, kPi / 2, 1e-9);
  EXPECT_NEAR(core::interpolateAtS(path, kPi / 2).kappa, 0.5, 1e-12);
}

TEST(Segments, RightTurnHasNegativeCurvature) {
  const Path path = generateFromSegments({}, {arc(1.0, -kPi / 2)}, TrajectoryParams{});
  EXPECT_NEAR(path.points[10].kappa, -1.0, 1e-12);
  EXPECT_NEAR(path.points.back().x, 1.0, 1e-9);
  EXPECT_NEAR(path.points.back().y, -1.0, 1e-9);
  EXPECT_NEAR(path.points.back().yaw, -kPi / 2, 1e-9);
}

TEST(Segments, LineToArcJunctionHasContinuousCurvature) {
  const TrajectoryParams params;  // transition 0.3 m
  const Path path = generateFromSegments({}, {line(1.0), arc(2.0, kPi / 2), line(1.0)}, params);
  expectWellFormed(path, params.ds_m);
  EXPECT_NEAR(path.length(), 2.0 + kPi, 1e-12);
  // 0.5 1/m blended over 0.3 m with a quintic smoothstep: at most 0.5 * 1.875 * 0.05 / 0.3.
  EXPECT_LT(maxKappaStep(path), 0.16);
  EXPECT_GT(maxKappaStep(path), 0.1);
  // Outside the transitions the curvature is the exact one; at the junction it is halfway.
  for (const auto& p : path.points) {
    if (p.s < 0.85 || p.s > 1.15 + kPi) {
      EXPECT_NEAR(p.kappa, 0.0, 1e-12) << p.s;
    }
    if (p.s > 1.15 && p.s < 0.85 + kPi) {
      EXPECT_NEAR(p.kappa, 0.5, 1e-12) << p.s;
    }
  }
  const SegmentChain chain({}, {line(1.0), arc(2.0, kPi / 2), line(1.0)}, params.transition_m);
  EXPECT_NEAR(chain.curvature(1.0), 0.25, 1e-12);
  // The heading after each transition is exact; positions move by about dk T^2 / 56 per junction.
  const auto& end = path.points.back();
  EXPECT_NEAR(end.yaw, kPi / 2, 1e-9);
  EXPECT_NEAR(end.x, 3.0, 0.003);
  EXPECT_NEAR(end.y, 3.0, 0.003);
  EXPECT_GT(std::hypot(end.x - 3.0, end.y - 3.0), 1e-4);  // but it is smoothed, not exact
  // The whole path stays within a few millimetres of the exact line-arc-line.
  for (const auto& p : path.points) {
    double d = 0.0;
    if (p.x <= 1.0) {
      d = std::abs(p.y);
    } else if (p.y >= 2.0) {
      d = std::abs(p.x - 3.0);
    } else {
      d = std::abs(std::hypot(p.x - 1.0, p.y - 2.0) - 2.0);
    }
    EXPECT_LT(d, 0.003) << p.s;
  }
}

// A jump in kappa shows as a step of its full size at any spacing; a continuous kappa has steps
// that shrink with the spacing.
void expectContinuousCurvature(const Path& coarse, const Path& fine) {
  const double coarse_step = maxKappaStep(coarse), fine_step = maxKappaStep(fine);
  EXPECT_GT(coarse_step, 0.0);
  EXPECT_LT(fine_step, 0.15 * coarse_step) << "coarse " << coarse_step << ", fine " << fine_step;
}

TEST(Segments, CurvatureIsContinuousAtEveryJunction) {
  // Jumps of 1, -3 and 2 1/m and a heading kink of 0.3 rad (the sine) and back.
  const std::vector<Segment> chain = {line(1.0), arc(1.0, 1.0), arc(0.5, -1.0), sine(1.0, 0.05, 1.0), line(0.5)};
  TrajectoryParams coarse, fine;
  fine.ds_m = 0.005;
  const Path a = generateFromSegments({}, chain, coarse);
  const Path b = generateFromSegments({}, chain, fine);
  expectWellFormed(a, coarse.ds_m);
  expectWellFormed(b, fine.ds_m);
  expectContinuousCurvature(a, b);
  EXPECT_LT(maxKappaStep(b), 0.2);  // per 5 mm: nothing near the 3 1/m jump of the exact chain
}

TEST(Segments, HeadingIsTheIntegralOfTheCurvature) {
  // On a 5 mm grid the trapezoid of kappa tracks the unwrapped heading closely everywhere.
  TrajectoryParams params;
  params.ds_m = 0.005;
  const Path path = generateFromSegments({0.0, 0.0, 3.0}, standardTrack(), params);
  double integral = 0.0, unwrapped = 0.0, worst = 0.0;
  for (std::size_t i = 1; i < path.points.size(); ++i) {
    const auto& a = path.points[i - 1];
    const auto& b = path.points[i];
    integral += 0.5 * (a.kappa + b.kappa) * (b.s - a.s);
    unwrapped += angleDiff(b.yaw, a.yaw);
    worst = std::max(worst, std::abs(integral - unwrapped));
  }
  EXPECT_LT(worst, 1e-4);
  EXPECT_NEAR(unwrapped, kPi / 2, 1e-9);
}

TEST(Segments, HeadingAfterEveryTransitionIsExact) {
  const SegmentChain chain({0.5, -1.0, 2.0}, {line(1.0), arc(1.0, 1.0), sine(1.5, 0.1, 0.7), arc(0.5, -2.0)}, 0.3);
  const auto transitions = chain.transitions();
  ASSERT_EQ(transitions.size(), 3u);  // line|arc, arc|sine, sine|arc; no start or end window
  for (const auto& [a, b] : transitions) {
    EXPECT_NEAR(chain.heading(a), chain.exactHeading(a), 1e-12) << a;
    EXPECT_NEAR(chain.heading(b), chain.exactHeading(b), 1e-12) << b;
    EXPECT_LE(b - a, 0.3 + 1e-12);
  }
  EXPECT_NEAR(chain.heading(chain.length()), 2.0 + 1.0 - 2.0, 1e-12);
}

TEST(Segments, TightArcIsSlowedByTheCurvatureLimit) {
  const TrajectoryParams params;  // 0.4 m/s, max curvature 2.5, max accel 0.5
  const Path path = generateFromSegments({}, {line(1.0), arc(0.2, kPi), line(1.0)}, params);
  expectWellFormed(path, params.ds_m);
  const double arc_mid = 1.0 + 0.1 * kPi;
  const auto mid = core::interpolateAtS(path, arc_mid);
  EXPECT_NEAR(mid.kappa, 5.0, 1e-12);
  EXPECT_NEAR(mid.v, 0.4 * 2.5 / 5.0, 1e-12);
  EXPECT_DOUBLE_EQ(path.points.front().v, 0.4);
  EXPECT_DOUBLE_EQ(path.points.back().v, 0.4);
  const auto& p = path.points;
  for (std::size_t i = 0; i < p.size(); ++i) {
    // The yaw-rate cap target * max_curvature holds everywhere.
    EXPECT_LE(p[i].v * std::abs(p[i].kappa), 0.4 * 2.5 + 1e-12) << i;
    if (i == 0) continue;
    // Speed changes obey v dv/ds <= a.
    EXPECT_LE(std::abs(p[i].v * p[i].v - p[i - 1].v * p[i - 1].v), 2.0 * 0.5 * (p[i].s - p[i - 1].s) + 1e-12) << i;
  }
  // The slow-down is anticipated: it starts before the curvature exceeds max_curvature, and it
  // takes (0.4^2 - 0.2^2) / (2 * 0.5) = 0.12 m.
  std::size_t first_slow = p.size(), first_curved = p.size(), first_slowest = p.size();
  for (std::size_t i = p.size(); i-- > 0;) {
    if (p[i].v < 0.4 - 1e-12) first_slow = i;
    if (std::abs(p[i].kappa) > 2.5) first_curved = i;
    if (p[i].v < 0.2 + 1e-12) first_slowest = i;
  }
  ASSERT_LT(first_slowest, p.size());
  EXPECT_LT(first_slow, first_curved);
  EXPECT_GE(p[first_slowest].s - p[first_slow].s, 0.12 - 0.05);
  EXPECT_DOUBLE_EQ(core::interpolateAtS(path, 0.5).v, 0.4);
}

TEST(Segments, LateralAccelerationLimitsTheSpeed) {
  TrajectoryParams params;
  params.target_speed_mps = 1.0;  // kappa = 1 < max_curvature, so only the lateral limit acts
  const Path path = generateFromSegments({}, {line(2.0), arc(1.0, kPi), line(2.0)}, params);
  expectWellFormed(path, params.ds_m);
  const auto mid = core::interpolateAtS(path, 2.0 + kPi / 2);
  EXPECT_NEAR(mid.kappa, 1.0, 1e-12);
  EXPECT_NEAR(mid.v, std::sqrt(0.5), 1e-12);
  for (const auto& p : path.points) EXPECT_LE(p.v * p.v * std::abs(p.kappa), 0.5 + 1e-12) << p.s;
  EXPECT_DOUBLE_EQ(path.points.front().v, 1.0);
}

TEST(Segments, TimestampsIntegrateTheSpeed) {
  const TrajectoryParams params;
  const Path path = generateFromSegments({}, {line(1.0), arc(0.2, kPi), line(1.0)}, params);
  const auto& p = path.points;
  for (std::size_t i = 1; i < p.size(); ++i) {
    const double dt = p[i].t - p[i - 1].t;
    const double ds = p[i].s - p[i - 1].s;
    EXPECT_GE(dt, ds / std::max(p[i].v, p[i - 1].v) - 1e-12) << i;
    EXPECT_LE(dt, ds / std::min(p[i].v, p[i - 1].v) + 1e-12) << i;
  }
  // Slower than 0.4 m/s in the curve: the path takes longer than length / target.
  EXPECT_GT(path.duration(), path.length() / 0.4 + 1.0);
}

TEST(Segments, StandardTrackLengthAndEndHeading) {
  const TrajectoryParams params;
  const Path path = generateFromSegments({}, standardTrack(), params);
  expectWellFormed(path, params.ds_m);
  const ReferenceSine ref(0.05, 1.0, 1.0);
  const double sine_length = ref.arcLength(1.0);
  EXPECT_NEAR(sine_length, 1.02424, 1e-5);  // a 5 cm wiggle adds 2.4 cm
  EXPECT_NEAR(segmentLength(sine(1.0, 0.05, 1.0)), sine_length, 1e-9);
  EXPECT_NEAR(path.length(), 3.0 + kPi + sine_length, 1e-9);
  const auto& end = path.points.back();
  EXPECT_NEAR(end.yaw, kPi / 2, 1e-9);
  // The exact end is (5, 3). The final sine is left along its axis, which shifts the end to
  // the right (+x here) by kink * T / 2 = atan(0.1 pi) * 0.15 = 4.6 cm, and straightens the
  // last wiggle, which moves the end forward by a few mm.
  const double kink = std::atan(2.0 * kPi * 0.05);
  EXPECT_NEAR(end.x - 5.0, kink * 0.3 / 2, 0.002);
  EXPECT_GT(end.y, 3.0);
  EXPECT_LT(end.y, 3.012);
  // The sine's peak curvature is 0.05 (2 pi)^2 = 1.97 1/m; the transitions add to it but stay
  // well below max_curvature, so the default track is driven at the target speed.
  double max_kappa = 0.0;
  for (const auto& p : path.points) max_kappa = std::max(max_kappa, std::abs(p.kappa));
  EXPECT_GT(max_kappa, 1.9);
  EXPECT_LT(max_kappa, 2.5);
  for (const auto& p : path.points) EXPECT_DOUBLE_EQ(p.v, 0.4) << p.s;
  EXPECT_NEAR(path.duration(), path.length() / 0.4, 1e-9);
}

TEST(Segments, KinksInsideThePathDoNotShiftItSideways) {
  // The standard track with a 1 m line after the sine: the sine is entered and left inside the
  // path, so both kinks are smoothed symmetrically. Exact end: (5, 4), heading pi/2.
  std::vector<Segment> track = standardTrack();
  track.push_back(line(1.0));
  const Path path = generateFromSegments({}, track, TrajectoryParams{});
  const auto& end = path.points.back();
  EXPECT_NEAR(end.yaw, kPi / 2, 1e-9);
  EXPECT_NEAR(end.x, 5.0, 0.001);   // sideways
  EXPECT_NEAR(end.y, 4.0, 0.006);   // along the path
}

TEST(Segments, SineMatchesItsExactCurveBetweenTheTransitions) {
  // Two periods from the origin. The one-sided transition at the start (the sine leaves the
  // start pose along its axis) offsets the rest by a constant vector; beyond it the shape,
  // heading and curvature are exact.
  const double a = 0.05, wl = 1.0, x_len = 2.0;
  const TrajectoryParams params;
  const Path path = generateFromSegments({}, {sine(x_len, a, wl)}, params);
  expectWellFormed(path, params.ds_m);
  EXPECT_EQ(path.points.front().x, 0.0);
  EXPECT_EQ(path.points.front().y, 0.0);
  EXPECT_EQ(path.points.front().yaw, 0.0);  // the start heading, not the sine's slope
  EXPECT_NEAR(path.points.back().yaw, 0.0, 1e-9);
  const ReferenceSine ref(a, wl, x_len + 0.1);
  double dx_first = 0.0, dy_first = 0.0;
  bool first = true;
  int checked = 0;
  for (const auto& p : path.points) {
    if (p.s < 0.3 || p.s > path.length() - 0.3) continue;
    const double x = ref.xAt(p.s);
    EXPECT_NEAR(p.yaw, ref.heading(x), 1e-7) << p.s;
    EXPECT_NEAR(p.kappa, ref.curvature(x), 1e-6) << p.s;
    if (first) {
      dx_first = p.x - x;
      dy_first = p.y - ref.y(x);
      first = false;
    }
    EXPECT_NEAR(p.x - x, dx_first, 1e-6) << p.s;
    EXPECT_NEAR(p.y - ref.y(x), dy_first, 1e-6) << p.s;
    ++checked;
  }
  EXPECT_GT(checked, 20);
  const double kink = std::atan(2.0 * kPi * a / wl);
  EXPECT_NEAR(dy_first, -kink * 0.3 / 2, 0.002);  // to the right of the nominal sine
  EXPECT_NEAR(dx_first, 0.0, 0.01);
}

TEST(Segments, SineAboveMaxCurvatureIsAllowedAndSlowsDown) {
  const TrajectoryParams params;
  // Peak curvature 0.05 (2 pi / 0.5)^2 = 7.9 1/m, over three times max_curvature.
  const Path path = generateFromSegments({}, {line(0.5), sine(1.0, 0.05, 0.5), line(0.5)}, params);
  expectWellFormed(path, params.ds_m);
  double max_kappa = 0.0, min_v = 1.0;
  for (const auto& p : path.points) {
    max_kappa = std::max(max_kappa, std::abs(p.kappa));
    min_v = std::min(min_v, p.v);
  }
  EXPECT_GT(max_kappa, 7.0);
  EXPECT_NEAR(min_v, 0.4 * 2.5 / max_kappa, 1e-12);
}

TEST(Segments, YawStaysWrappedAndContinuousThroughPlusMinusPi) {
  const TrajectoryParams params;
  const Path path = generateFromSegments({0.0, 0.0, 3.0}, {line(0.5), arc(1.0, 1.0), line(0.5)}, params);
  expectWellFormed(path, params.ds_m);
  bool positive = false, negative = false;
  for (std::size_t i = 1; i < path.points.size(); ++i) {
    const auto& p = path.points[i];
    positive |= p.yaw > 3.0;
    negative |= p.yaw < -3.0;
    EXPECT_LE(std::abs(angleDiff(p.yaw, path.points[i - 1].yaw)), 1.0 * params.ds_m + 1e-9) << i;
  }
  EXPECT_TRUE(positive);
  EXPECT_TRUE(negative);
  EXPECT_NEAR(path.points.back().yaw, core::wrapAngle(4.0), 1e-9);
}

TEST(Segments, InvalidSegmentsThrowInvalidArgument) {
  const TrajectoryParams params;
  EXPECT_THROW(generateFromSegments({}, {}, params), std::invalid_argument);
  EXPECT_THROW(generateFromSegments({}, {line(0.0)}, params), std::invalid_argument);
  EXPECT_THROW(generateFromSegments({}, {arc(1.0, 0.0)}, params), std::invalid_argument);
  EXPECT_THROW(generateFromSegments({}, {sine(1.0, -0.1, 1.0)}, params), std::invalid_argument);
  EXPECT_THROW(generateFromSegments({}, {Segment{.type = "spiral"}}, params), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Waypoints.

// The samples equal to each waypoint, in order (every waypoint is a sample).
std::vector<std::size_t> waypointSamples(const Path& path, const std::vector<Pose2>& waypoints) {
  std::vector<std::size_t> out;
  std::size_t from = 0;
  for (const auto& w : waypoints) {
    for (std::size_t i = from; i < path.points.size(); ++i) {
      if (std::hypot(path.points[i].x - w.x, path.points[i].y - w.y) < 1e-9) {
        out.push_back(i);
        from = i + 1;
        break;
      }
    }
  }
  return out;
}

TEST(Waypoints, PassThroughEveryWaypointWithItsHeading) {
  const std::vector<Pose2> w = {{0.0, 0.0, 0.0}, {1.0, 0.3, 0.4}, {2.0, 1.0, 1.2}, {2.2, 2.0, 2.0}, {1.5, 2.5, -3.0}};
  const TrajectoryParams params;
  const Path path = generateFromWaypoints(w, params);
  expectWellFormed(path, params.ds_m);
  const auto idx = waypointSamples(path, w);
  ASSERT_EQ(idx.size(), w.size());
  EXPECT_EQ(idx.front(), 0u);
  EXPECT_EQ(idx.back(), path.points.size() - 1);
  for (std::size_t i = 0; i < w.size(); ++i) {
    EXPECT_NEAR(angleDiff(path.points[idx[i]].yaw, w[i].yaw), 0.0, 1e-9) << i;
  }
  // Curvature is continuous across the waypoints (the legs share the waypoint's curvature).
  TrajectoryParams fine;
  fine.ds_m = 0.005;
  expectContinuousCurvature(path, generateFromWaypoints(w, fine));
  // Spacing is uniform on each leg and at most ds.
  for (std::size_t leg = 0; leg + 1 < idx.size(); ++leg) {
    const double step = path.points[idx[leg] + 1].s - path.points[idx[leg]].s;
    for (std::size_t i = idx[leg] + 1; i <= idx[leg + 1]; ++i) {
      EXPECT_NEAR(path.points[i].s - path.points[i - 1].s, step, 1e-9) << i;
    }
  }
}

TEST(Waypoints, QuarterCircleGivesNearlyConstantCurvature) {
  const TrajectoryParams params;
  const Path path = generateFromWaypoints({{0.0, 0.0, 0.0}, {2.0, 2.0, kPi / 2}}, params);
  expectWellFormed(path, params.ds_m);
  EXPECT_NEAR(path.length(), kPi, 0.01);
  for (const auto& p : path.points) {
    EXPECT_NEAR(p.kappa, 0.5, 0.02) << p.s;
    EXPECT_NEAR(std::hypot(p.x, p.y - 2.0), 2.0, 0.005) << p.s;
  }
  EXPECT_NEAR(path.points.front().kappa, 0.5, 1e-9);
  EXPECT_NEAR(path.points.back().kappa, 0.5, 1e-9);
}

TEST(Waypoints, PointsOnACircleThroughPlusMinusPiStayOnTheCircle) {
  // Counter-clockwise on the unit circle from 0.3 pi to 0.9 pi: the heading passes +-pi.
  std::vector<Pose2> w;
  for (int i = 0; i <= 6; ++i) {
    const double phi = (0.3 + 0.1 * i) * kPi;
    w.push_back({std::cos(phi), std::sin(phi), core::wrapAngle(phi + kPi / 2)});
  }
  const TrajectoryParams params;
  const Path path = generateFromWaypoints(w, params);
  expectWellFormed(path, params.ds_m);
  EXPECT_EQ(waypointSamples(path, w).size(), w.size());
  bool positive = false, negative = false;
  for (std::size_t i = 0; i < path.points.size(); ++i) {
    const auto& p = path.points[i];
    positive |= p.yaw > 3.0;
    negative |= p.yaw < -3.0;
    EXPECT_NEAR(p.kappa, 1.0, 0.01) << p.s;
    EXPECT_NEAR(std::hypot(p.x, p.y), 1.0, 1e-3) << p.s;
    if (i > 0) {
      EXPECT_LE(std::abs(angleDiff(p.yaw, path.points[i - 1].yaw)), 0.06) << i;
    }
  }
  EXPECT_TRUE(positive);
  EXPECT_TRUE(negative);
}

TEST(Waypoints, StraightWaypointsGiveAStraightLine) {
  const TrajectoryParams params;
  const Path path = generateFromWaypoints({{0.0, 1.0, 0.0}, {1.0, 1.0, 0.0}, {3.0, 1.0, 0.0}}, params);
  expectWellFormed(path, params.ds_m);
  EXPECT_NEAR(path.length(), 3.0, 1e-9);
  for (const auto& p : path.points) {
    EXPECT_NEAR(p.y, 1.0, 1e-12);
    EXPECT_NEAR(p.kappa, 0.0, 1e-12);
    EXPECT_NEAR(p.t, p.s / 0.4, 1e-9);
  }
}

TEST(Waypoints, HalfTurnsTurnTowardsTheNextWaypoint) {
  // Heading 0 -> pi is +-pi apart; the next waypoint's side decides the direction.
  const TrajectoryParams params;
  for (const double side : {1.0, -1.0}) {
    const Path path = generateFromWaypoints({{0.0, 0.0, 0.0}, {0.0, side, kPi}}, params);
    expectWellFormed(path, params.ds_m);
    for (const auto& p : path.points) {
      EXPECT_GT(p.kappa * side, 1.0) << side << " " << p.s;  // about 2 1/m: a half circle of radius 0.5 m
      EXPECT_LT(p.kappa * side, 3.0) << side << " " << p.s;
      EXPECT_GT(p.x, -1e-9) << side << " " << p.s;
    }
    EXPECT_NEAR(path.length(), kPi * 0.5, 0.05);
  }
}

TEST(Waypoints, InvalidWaypointsThrowInvalidArgument) {
  const TrajectoryParams params;
  EXPECT_THROW(generateFromWaypoints({{0.0, 0.0, 0.0}}, params), std::invalid_argument);
  EXPECT_THROW(generateFromWaypoints({{0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}}, params), std::invalid_argument);
  EXPECT_THROW(generatePath(PathSpec{}), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Parsing.

std::string errorOf(const std::string& text, const std::string& prefix = "path.") {
  return test_support::errorOf([&] { readPathSpec(Json::parse(text), "scenario.json", prefix); });
}

TEST(PathSpecParsing, ReadsSegmentsStartAndParameters) {
  const Json j = Json::parse(R"({
    "start": {"x": 1.5, "y": -2, "yaw": 0.5},
    "segments": [{"type": "line", "length_m": 3},
                 {"type": "arc", "radius_m": 2, "angle_rad": 1.5707963267948966},
                 {"type": "sine", "length_m": 1, "amplitude_m": 0.05, "wavelength_m": 1}],
    "ds_m": 0.02, "target_speed_mps": 0.3, "transition_m": 0.2})");
  const PathSpec spec = readPathSpec(j, "scenario.json");
  EXPECT_EQ(spec.start.x, 1.5);
  EXPECT_EQ(spec.start.y, -2.0);
  EXPECT_EQ(spec.start.yaw, 0.5);
  ASSERT_EQ(spec.segments.size(), 3u);
  EXPECT_EQ(spec.segments[0].type, "line");
  EXPECT_EQ(spec.segments[0].length_m, 3.0);
  EXPECT_EQ(spec.segments[1].radius_m, 2.0);
  EXPECT_EQ(spec.segments[2].wavelength_m, 1.0);
  EXPECT_TRUE(spec.waypoints.empty());
  EXPECT_EQ(spec.params.ds_m, 0.02);
  EXPECT_EQ(spec.params.target_speed_mps, 0.3);
  EXPECT_EQ(spec.params.transition_m, 0.2);
  EXPECT_EQ(spec.params.max_curvature, 2.5);  // default kept

  const Path path = generatePath(spec);
  const Path direct = generateFromSegments(spec.start, spec.segments, spec.params);
  ASSERT_EQ(path.points.size(), direct.points.size());
  EXPECT_EQ(path.points.back().x, direct.points.back().x);
  EXPECT_EQ(path.points.front().x, 1.5);
  EXPECT_EQ(path.points.front().yaw, 0.5);
  EXPECT_NEAR(path.points[1].s, 0.02, 1e-3);
}

TEST(PathSpecParsing, StartDefaultsToTheOrigin) {
  const PathSpec spec = readPathSpec(Json::parse(R"({"segments": [{"type": "line", "length_m": 1}]})"), "s.json");
  EXPECT_EQ(spec.start.x, 0.0);
  EXPECT_EQ(spec.start.y, 0.0);
  EXPECT_EQ(spec.start.yaw, 0.0);
}

TEST(PathSpecParsing, ReadsWaypoints) {
  const PathSpec spec = readPathSpec(
      Json::parse(R"({"waypoints": [{"x": 0, "y": 0, "yaw": 0}, {"x": 2, "y": 2, "yaw": 1.5707963267948966}]})"),
      "s.json");
  ASSERT_EQ(spec.waypoints.size(), 2u);
  EXPECT_EQ(spec.waypoints[1].x, 2.0);
  EXPECT_TRUE(spec.segments.empty());
  const Path path = generatePath(spec);
  EXPECT_NEAR(path.points.back().x, 2.0, 1e-12);
  EXPECT_NEAR(path.points.back().yaw, kPi / 2, 1e-12);
}

struct ErrorCase {
  const char* json;
  const char* expected;
};

TEST(PathSpecParsing, ErrorsNameTheFileAndTheFullKey) {
  const ErrorCase cases[] = {
      {R"({"segments": [{"type": "line", "length_m": 3}, {"type": "arc", "radius_m": 2, "angle_rad": 1},
                        {"type": "arc", "radius_m": -1, "angle_rad": 1}]})",
       "scenario.json: path.segments[2].radius_m must be > 0"},
      {R"({"segments": [{"type": "arc", "radius_m": 1, "angle_rad": 0}]})", "scenario.json: path.segments[0].angle_rad"},
      {R"({"segments": [{"type": "arc", "angle_rad": 1}]})", "path.segments[0].radius_m is required for an arc segment"},
      {R"({"segments": [{"type": "arc", "radius_m": "2", "angle_rad": 1}]})",
       "path.segments[0].radius_m must be a number, got string"},
      {R"({"segments": [{"type": "line", "length_m": 1}, {"type": "arc", "radius": 2, "angle_rad": 1}]})",
       "path.segments[1].radius is not a key of an arc segment"},
      {R"({"segments": [{"type": "line", "length_m": 0}]})", "path.segments[0].length_m must be > 0"},
      {R"({"segments": [{"type": "line"}]})", "path.segments[0].length_m is required"},
      {R"({"segments": [{"type": "sine", "length_m": 1, "amplitude_m": -0.05, "wavelength_m": 1}]})",
       "path.segments[0].amplitude_m must be > 0"},
      {R"({"segments": [{"type": "sine", "length_m": 1, "amplitude_m": 0.05, "wavelength_m": 0}]})",
       "path.segments[0].wavelength_m must be > 0"},
      {R"({"segments": [{"type": "sine", "amplitude_m": 0.05, "wavelength_m": 1}]})",
       "path.segments[0].length_m is required for a sine segment"},
      {R"({"segments": [{"type": "spiral", "length_m": 1}]})", "path.segments[0].type = \"spiral\" is not one of"},
      {R"({"segments": [{"length_m": 1}]})", "path.segments[0].type is required"},
      {R"({"segments": [{"type": 3}]})", "path.segments[0].type must be a string"},
      {R"({"segments": [3]})", "path.segments[0] must be a segment object"},
      {R"({"segments": {"type": "line"}})", "path.segments must be an array"},
      {R"({"segments": []})", "path.segments must not be empty"},
      {R"({"segments": [{"type": "line", "length_m": 1}], "speed": 1})", "scenario.json: unknown key path.speed"},
      {R"({"segments": [{"type": "line", "length_m": 1}], "ds_m": "fine"})", "scenario.json: path.ds_m must be a number"},
      {R"({"segments": [{"type": "line", "length_m": 1}], "ds_m": 0})", "scenario.json: path.ds_m = 0 is out of range"},
      {R"({"segments": [{"type": "line", "length_m": 1}], "start": {"x": 0, "y": 0}})",
       "path.start.yaw is required for a pose"},
      {R"({"segments": [{"type": "line", "length_m": 1}], "start": {"x": 0, "y": 0, "yaw": 0, "z": 0}})",
       "path.start.z is not a key of a pose"},
      {R"({"segments": [{"type": "line", "length_m": 1}], "start": [0, 0, 0]})", "path.start must be a pose object"},
      {R"({"segments": [{"type": "line", "length_m": 1}], "waypoints": []})",
       "scenario.json: path has both segments and waypoints"},
      {R"({"ds_m": 0.05})", "scenario.json: path needs either segments"},
      {R"({"waypoints": [{"x": 0, "y": 0, "yaw": 0}]})", "path.waypoints needs at least 2 waypoints, got 1"},
      {R"({"waypoints": [{"x": 0, "y": 0, "yaw": 0}, {"x": 1, "y": 0}]})", "path.waypoints[1].yaw is required"},
      {R"({"waypoints": [{"x": 0, "y": 0, "yaw": 0}, {"x": 0, "y": 0, "yaw": 1}]})",
       "path.waypoints[1] is at the same position as path.waypoints[0]"},
      {R"({"waypoints": [{"x": 0, "y": 0, "yaw": 0}, {"x": 1, "y": 0, "yaw": 0}], "start": {"x": 0, "y": 0, "yaw": 0}})",
       "path.start is only used with segments"},
      {R"({"waypoints": "a,b"})", "path.waypoints must be an array"},
      {R"({"segments": [{"type": "line", "length_m": 1e6}]})", "samples"},
      // Found by carbench-fuzz: a 411 km figure eight took 10 s to validate (fuzz/regressions/config).
      {R"({"segments": [{"type": "arc", "radius_m": 65536, "angle_rad": 6.283185307179586}]})", "samples"},
      {R"([1, 2])", "scenario.json: path must be an object"},
  };
  for (const auto& c : cases) {
    const std::string e = errorOf(c.json);
    EXPECT_NE(e.find(c.expected), std::string::npos) << "input: " << c.json << "\nerror: " << e;
  }
}

TEST(PathSpecParsing, ErrorsUseTheGivenPrefix) {
  const std::string e = errorOf(R"({"segments": [{"type": "arc", "radius_m": 0, "angle_rad": 1}]})", "scenario.path.");
  EXPECT_NE(e.find("scenario.json: scenario.path.segments[0].radius_m must be > 0"), std::string::npos) << e;
}

TEST(PathSpecParsing, TrajectoryParamsDescribeThemselves) {
  const auto rows = core::describeParams<TrajectoryParams>("path.");
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[0].key, "path.ds_m");
  EXPECT_EQ(rows[5].key, "path.transition_m");
  const TrajectoryParams back = core::readParams<TrajectoryParams>(nullptr, "x");
  EXPECT_EQ(back.transition_m, 0.3);
}

}  // namespace
}  // namespace carbench::planning
