#include "planning/segment_chain.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "core/angles.h"
#include "planning/quintic.h"

namespace carbench::planning {
namespace {

// Below these a junction is already smooth and gets no transition.
constexpr double kCurvatureJumpTolerance = 1e-9;  // 1/m
constexpr double kHeadingKinkTolerance = 1e-9;    // rad
// Intervals of the table of the integrated blended curvature over one transition (Simpson per
// interval, cubic Hermite in between: errors far below 1e-12 rad).
constexpr int kBlendTableIntervals = 256;

std::string positive(double v) { return fmt::format("must be > 0, got {:g}", v); }

}  // namespace

SegmentProblem checkSegment(const Segment& s) {
  auto bad = [](double v) { return !std::isfinite(v) || v <= 0.0; };
  if (s.type == "line") {
    if (bad(s.length_m)) return {"length_m", positive(s.length_m)};
  } else if (s.type == "arc") {
    if (bad(s.radius_m)) return {"radius_m", positive(s.radius_m)};
    if (!std::isfinite(s.angle_rad) || s.angle_rad == 0.0) {
      return {"angle_rad", fmt::format("must be a non-zero angle (positive turns left), got {:g}", s.angle_rad)};
    }
  } else if (s.type == "sine") {
    if (bad(s.length_m)) return {"length_m", positive(s.length_m)};
    if (bad(s.amplitude_m)) return {"amplitude_m", positive(s.amplitude_m)};
    if (bad(s.wavelength_m)) return {"wavelength_m", positive(s.wavelength_m)};
    if (const double slope = 2.0 * core::kPi * s.amplitude_m / s.wavelength_m; slope > kMaxSineSlope) {
      return {"amplitude_m", fmt::format("= {:g} with wavelength_m = {:g} is a slope 2 pi amplitude / wavelength of {:.4g}; "
                                         "at most {:g} (headings within +-87 deg)",
                                         s.amplitude_m, s.wavelength_m, slope, kMaxSineSlope)};
    }
  } else {
    return {"type", fmt::format("= \"{}\" is not one of: line, arc, sine", s.type)};
  }
  return {};
}

// ---------------------------------------------------------------------------------------------

SineCurve::SineCurve(double amplitude_m, double wavelength_m)
    : amplitude_(amplitude_m), wavelength_(wavelength_m), k_(2.0 * core::kPi / wavelength_m) {
  slope_ = amplitude_ * k_;
  root_ = std::sqrt(1.0 + slope_ * slope_);
  modulus_ = slope_ / root_;
  // A quarter period of x stretches to (root / k) * E(modulus) of arc length.
  mean_stretch_ = root_ * std::comp_ellint_2(modulus_) / (0.5 * core::kPi);
}

// sigma(x) = integral of sqrt(1 + slope^2 cos^2(k x)) dx
//          = (root / k) * E(k x | modulus), with 1 + slope^2 cos^2 = root^2 (1 - modulus^2 sin^2).
double SineCurve::arcLengthAt(double x) const { return root_ / k_ * std::ellint_2(modulus_, k_ * x); }

double SineCurve::xAt(double sigma) const {
  if (sigma == 0.0) return 0.0;
  // sigma(x) is odd and 1 <= dsigma/dx <= root: a safeguarded Newton iteration in that bracket.
  double lo = sigma > 0.0 ? sigma / root_ : sigma;
  double hi = sigma > 0.0 ? sigma : sigma / root_;
  double x = std::clamp(sigma / mean_stretch_, lo, hi);
  const double tolerance = 1e-13 * std::max(1.0, std::abs(sigma));
  for (int i = 0; i < 100; ++i) {
    const double f = arcLengthAt(x) - sigma;
    if (std::abs(f) <= tolerance) break;
    if (f > 0.0) {
      hi = x;
    } else {
      lo = x;
    }
    const double c = std::cos(k_ * x);
    double next = x - f / std::sqrt(1.0 + slope_ * slope_ * c * c);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (next == x) break;
    x = next;
  }
  return x;
}

double SineCurve::headingAt(double x) const { return std::atan(slope_ * std::cos(k_ * x)); }

double SineCurve::curvatureAt(double x) const {
  const double c = std::cos(k_ * x);
  const double q = 1.0 + slope_ * slope_ * c * c;
  return -amplitude_ * k_ * k_ * std::sin(k_ * x) / (q * std::sqrt(q));
}

// ---------------------------------------------------------------------------------------------

SegmentChain::SegmentChain(const core::Pose2& start, const std::vector<Segment>& segments, double transition_m)
    : start_(start) {
  if (segments.empty()) throw std::invalid_argument("generateFromSegments: no segments");
  if (!(transition_m > 0.0)) throw std::invalid_argument("generateFromSegments: transition_m must be > 0");
  if (!std::isfinite(start.x) || !std::isfinite(start.y) || !std::isfinite(start.yaw)) {
    throw std::invalid_argument("generateFromSegments: the start pose is not finite");
  }
  addPieces(segments);
  addTransitions(transition_m);
}

void SegmentChain::addPieces(const std::vector<Segment>& segments) {
  double s = 0.0;
  double yaw = start_.yaw;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const Segment& seg = segments[i];
    if (const SegmentProblem problem = checkSegment(seg); !problem.key.empty()) {
      throw std::invalid_argument(fmt::format("generateFromSegments: segments[{}].{} {}", i, problem.key, problem.what));
    }
    Piece p;
    p.s0 = s;
    p.axis_yaw = yaw;
    p.exit_yaw = yaw;
    if (seg.type == "line") {
      p.kind = Kind::kLine;
      p.length = seg.length_m;
    } else if (seg.type == "arc") {
      p.kind = Kind::kArc;
      p.kappa = (seg.angle_rad > 0.0 ? 1.0 : -1.0) / seg.radius_m;
      p.length = seg.radius_m * std::abs(seg.angle_rad);
      p.exit_yaw = yaw + seg.angle_rad;
    } else {
      p.kind = Kind::kSine;
      p.sine = SineCurve(seg.amplitude_m, seg.wavelength_m);
      p.length = p.sine.arcLengthAt(seg.length_m);
    }
    pieces_.push_back(p);
    s += p.length;
    yaw = p.exit_yaw;
  }
  length_ = s;
}

void SegmentChain::addTransitions(double transition_m) {
  // A sine leaves the start pose along its axis: one-sided transition inside the first piece.
  const Piece& first = pieces_.front();
  if (std::abs(pieceHeading(first, 0.0)) > kHeadingKinkTolerance) {
    const double t = std::min(transition_m, 0.5 * first.length);
    addWindow(0.0, t, 0, 0, first.axis_yaw, first.axis_yaw + pieceHeading(first, t));
  }
  for (std::size_t i = 0; i + 1 < pieces_.size(); ++i) {
    const Piece& l = pieces_[i];
    const Piece& r = pieces_[i + 1];
    const double jump = pieceCurvature(r, 0.0) - pieceCurvature(l, l.length);
    const double kink = (r.axis_yaw + pieceHeading(r, 0.0)) - (l.axis_yaw + pieceHeading(l, l.length));
    if (std::abs(jump) <= kCurvatureJumpTolerance && std::abs(kink) <= kHeadingKinkTolerance) continue;
    const double t = std::min(transition_m, 0.5 * std::min(l.length, r.length));
    const double a = r.s0 - 0.5 * t;
    const double b = r.s0 + 0.5 * t;
    addWindow(a, b, i, i + 1, l.axis_yaw + pieceHeading(l, a - l.s0), r.axis_yaw + pieceHeading(r, b - r.s0));
  }
  // ... and the path ends heading along the last axis.
  const Piece& last = pieces_.back();
  if (std::abs(last.exit_yaw - (last.axis_yaw + pieceHeading(last, last.length))) > kHeadingKinkTolerance) {
    const double t = std::min(transition_m, 0.5 * last.length);
    const std::size_t k = pieces_.size() - 1;
    addWindow(length_ - t, length_, k, k, last.axis_yaw + pieceHeading(last, last.length - t), last.exit_yaw);
  }
}

void SegmentChain::addWindow(double a, double b, std::size_t left, std::size_t right, double psi_a, double psi_b) {
  Window w;
  w.a = a;
  w.b = b;
  w.left = left;
  w.right = right;
  w.psi_a = psi_a;
  const int n = kBlendTableIntervals;
  const double h = (b - a) / n;
  w.blend_integral.assign(n + 1, 0.0);
  for (int j = 0; j < n; ++j) {
    const double s0 = a + j * h;
    w.blend_integral[j + 1] =
        w.blend_integral[j] + h / 6.0 * (blend(w, s0) + 4.0 * blend(w, s0 + 0.5 * h) + blend(w, s0 + h));
  }
  // The bump supplies the rest of the heading change, so the heading at b is exactly psi_b.
  w.bump = (psi_b - psi_a) - w.blend_integral.back();
  windows_.push_back(std::move(w));
}

double SegmentChain::pieceCurvature(const Piece& p, double sigma) const {
  switch (p.kind) {
    case Kind::kLine:
      return 0.0;
    case Kind::kArc:
      return p.kappa;
    case Kind::kSine:
      return p.sine.curvatureAt(p.sine.xAt(sigma));
  }
  return 0.0;
}

double SegmentChain::pieceHeading(const Piece& p, double sigma) const {
  switch (p.kind) {
    case Kind::kLine:
      return 0.0;
    case Kind::kArc:
      return p.kappa * sigma;
    case Kind::kSine:
      return p.sine.headingAt(p.sine.xAt(sigma));
  }
  return 0.0;
}

// The cross-faded curvature of a transition. Both pieces are evaluated with their natural
// extension beyond their ends (constant for lines and arcs, the continued sine), so the blend
// is smooth across the junction itself.
double SegmentChain::blend(const Window& w, double s) const {
  const Piece& l = pieces_[w.left];
  const Piece& r = pieces_[w.right];
  const double u = (s - w.a) / (w.b - w.a);
  const double f = smoothstep5(u);
  const double kl = pieceCurvature(l, s - l.s0);
  const double kr = w.right == w.left ? kl : pieceCurvature(r, s - r.s0);
  return (1.0 - f) * kl + f * kr;
}

std::size_t SegmentChain::pieceAt(double s) const {
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), s, [](double v, const Piece& p) { return v < p.s0; });
  return it == pieces_.begin() ? 0 : static_cast<std::size_t>(it - pieces_.begin()) - 1;
}

double SegmentChain::curvature(double s) const {
  s = std::clamp(s, 0.0, length_);
  auto it = std::upper_bound(windows_.begin(), windows_.end(), s, [](double v, const Window& w) { return v < w.a; });
  if (it != windows_.begin()) {
    const Window& w = *(it - 1);
    if (s <= w.b) {
      const double u = (s - w.a) / (w.b - w.a);
      return blend(w, s) + w.bump * smoothstep5Derivative(u) / (w.b - w.a);
    }
  }
  const Piece& p = pieces_[pieceAt(s)];
  return pieceCurvature(p, s - p.s0);
}

double SegmentChain::heading(double s) const {
  s = std::clamp(s, 0.0, length_);
  auto it = std::upper_bound(windows_.begin(), windows_.end(), s, [](double v, const Window& w) { return v < w.a; });
  if (it != windows_.begin()) {
    const Window& w = *(it - 1);
    if (s <= w.b) {
      const double span = w.b - w.a;
      const double u = (s - w.a) / span;
      const int n = kBlendTableIntervals;
      const int j = std::clamp(static_cast<int>(u * n), 0, n - 1);
      const double h = span / n;
      const double s0 = w.a + j * h;
      // Cubic Hermite on the table, with the blended curvature as its slope.
      const double t = (s - s0) / h;
      const double i0 = w.blend_integral[j], i1 = w.blend_integral[j + 1];
      const double d0 = blend(w, s0) * h, d1 = blend(w, s0 + h) * h;
      const double t2 = t * t, t3 = t2 * t;
      const double integral = (2 * t3 - 3 * t2 + 1) * i0 + (t3 - 2 * t2 + t) * d0 + (-2 * t3 + 3 * t2) * i1 + (t3 - t2) * d1;
      return w.psi_a + integral + w.bump * smoothstep5(u);
    }
  }
  return exactHeading(s);
}

double SegmentChain::exactHeading(double s) const {
  s = std::clamp(s, 0.0, length_);
  const Piece& p = pieces_[pieceAt(s)];
  return p.axis_yaw + pieceHeading(p, s - p.s0);
}

std::vector<std::pair<double, double>> SegmentChain::transitions() const {
  std::vector<std::pair<double, double>> out;
  for (const Window& w : windows_) out.emplace_back(w.a, w.b);
  return out;
}

double SegmentChain::maxStep(double s0, double s1) const {
  double h = s1 - s0;
  for (const Window& w : windows_) {
    if (w.b >= s0 && w.a <= s1) h = std::min(h, (w.b - w.a) / 32.0);
  }
  for (std::size_t i = pieceAt(s0); i < pieces_.size() && pieces_[i].s0 <= s1; ++i) {
    const Piece& p = pieces_[i];
    if (p.kind == Kind::kArc) h = std::min(h, 0.02 / std::abs(p.kappa));
    if (p.kind == Kind::kSine) h = std::min({h, p.sine.wavelength() / 64.0, 0.02 / p.sine.peakCurvature()});
  }
  return h;
}

core::Path SegmentChain::sample(double ds) const {
  if (!(ds > 0.0)) throw std::invalid_argument("generateFromSegments: ds_m must be > 0");
  const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(length_ / ds - 1e-9)));
  core::Path path;
  path.points.reserve(n + 1);
  double x = start_.x, y = start_.y;
  double s = 0.0;
  for (std::size_t i = 0;; ++i) {
    core::PathPoint p;
    p.x = x;
    p.y = y;
    p.yaw = core::wrapAngle(heading(s));
    p.s = s;
    p.kappa = curvature(s);
    path.points.push_back(p);
    if (i == n) break;
    const double s_next = i + 1 == n ? length_ : length_ * static_cast<double>(i + 1) / static_cast<double>(n);
    // Position = integral of (cos, sin) of the heading: Simpson on at least 10 substeps.
    const double h_max = std::min(maxStep(s, s_next), (s_next - s) / 10.0);
    const int m = static_cast<int>(std::ceil((s_next - s) / h_max - 1e-9));
    const double h = (s_next - s) / m;
    double psi0 = heading(s);
    for (int j = 0; j < m; ++j) {
      const double sj = s + j * h;
      const double psi_mid = heading(sj + 0.5 * h);
      const double psi1 = heading(j + 1 == m ? s_next : sj + h);
      x += h / 6.0 * (std::cos(psi0) + 4.0 * std::cos(psi_mid) + std::cos(psi1));
      y += h / 6.0 * (std::sin(psi0) + 4.0 * std::sin(psi_mid) + std::sin(psi1));
      psi0 = psi1;
    }
    s = s_next;
  }
  return path;
}

}  // namespace carbench::planning
