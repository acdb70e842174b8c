// A chain of analytic segments as a smoothed curvature profile kappa(s) over arc length, and
// its sampling by integration (see the top of trajectory.h for the method and its tolerances).
// Internal to the planning module; the public entry point is generateFromSegments().
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "core/path.h"
#include "core/se2.h"
#include "planning/trajectory.h"

namespace carbench::planning {

// The first problem of a segment, e.g. {"radius_m", "must be > 0, got -1"}; an empty key when
// the segment is valid.
struct SegmentProblem {
  std::string key;
  std::string what;
};
SegmentProblem checkSegment(const Segment& segment);

// The steepest sine a path may hold: slope 2 pi amplitude / wavelength <= 20 (headings within
// +-87 deg of the segment's direction). Steeper ones are no car's path, and sampling them by
// inverting the elliptic arc length costs minutes (slope 1600 ran past 5 minutes).
inline constexpr double kMaxSineSlope = 20.0;

// y = amplitude * sin(k x) with k = 2 pi / wavelength, described by its arc length sigma
// (m, from x = 0; negative for x < 0, so the curve extends naturally beyond both ends).
class SineCurve {
 public:
  SineCurve() = default;
  SineCurve(double amplitude_m, double wavelength_m);

  double arcLengthAt(double x) const;  // m, exact (elliptic integral of the second kind)
  double xAt(double sigma) const;      // inverse of arcLengthAt
  double headingAt(double x) const;    // rad, atan(dy/dx)
  double curvatureAt(double x) const;  // 1/m, signed
  double peakCurvature() const { return amplitude_ * k_ * k_; }
  double wavelength() const { return wavelength_; }

 private:
  double amplitude_ = 0.0;
  double wavelength_ = 1.0;
  double k_ = 1.0;
  double slope_ = 0.0;  // amplitude * k: the largest dy/dx
  double root_ = 1.0;   // sqrt(1 + slope^2)
  double modulus_ = 0.0;
  double mean_stretch_ = 1.0;  // arc length per unit x over a period
};

class SegmentChain {
 public:
  // Throws std::invalid_argument for an empty list or an invalid segment.
  SegmentChain(const core::Pose2& start, const std::vector<Segment>& segments, double transition_m);

  double length() const { return length_; }

  // The smoothed curvature (1/m) at arc length s (clamped to the chain).
  double curvature(double s) const;

  // The heading (rad, unwrapped) of the smoothed chain at s: the integral of curvature(),
  // evaluated in closed form outside the transitions and from a fine table inside them.
  double heading(double s) const;

  // The heading (rad, unwrapped) of the exact, unsmoothed chain at s; at a junction, the value
  // of the segment that starts there.
  double exactHeading(double s) const;

  // Samples x, y, yaw, s and kappa with spacing length / ceil(length / ds) (v and t are 0).
  core::Path sample(double ds) const;

  // The transitions, as [begin, end] arc-length intervals (m), for tests and diagnostics.
  std::vector<std::pair<double, double>> transitions() const;

 private:
  enum class Kind { kLine, kArc, kSine };
  struct Piece {
    Kind kind = Kind::kLine;
    double s0 = 0.0;        // m, arc length at the start of the piece
    double length = 0.0;    // m, arc length of the piece
    double axis_yaw = 0.0;  // rad, unwrapped heading of the piece's axis at its start
    double exit_yaw = 0.0;  // rad, axis heading after the piece
    double kappa = 0.0;     // 1/m, arcs
    SineCurve sine;         // sines
  };
  struct Window {
    double a = 0.0, b = 0.0;  // m, the transition interval
    std::size_t left = 0, right = 0;
    double psi_a = 0.0;  // rad, heading at a
    double bump = 0.0;   // rad, heading absorbed by the bump kernel
    // Integral of the blended curvature from a, at kBlendTableIntervals + 1 equidistant nodes.
    std::vector<double> blend_integral;
  };

  // The pieces of the exact chain from the start pose, and its length.
  void addPieces(const std::vector<Segment>& segments);
  // A transition wherever the exact chain's curvature jumps or its heading kinks, and at a
  // sine's start and end.
  void addTransitions(double transition_m);
  // The transition [a, b] between pieces `left` and `right`, from heading psi_a to psi_b.
  void addWindow(double a, double b, std::size_t left, std::size_t right, double psi_a, double psi_b);
  double pieceCurvature(const Piece& p, double sigma) const;
  double pieceHeading(const Piece& p, double sigma) const;  // relative to p.axis_yaw
  double blend(const Window& w, double s) const;
  std::size_t pieceAt(double s) const;
  // The largest integration step (m) that resolves the curvature profile on [s0, s1].
  double maxStep(double s0, double s1) const;

  core::Pose2 start_;
  std::vector<Piece> pieces_;
  std::vector<Window> windows_;
  double length_ = 0.0;
};

}  // namespace carbench::planning
