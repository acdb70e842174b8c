#include "control/pure_pursuit.h"

#include <cmath>

#include <fmt/format.h>

#include "core/error.h"
#include "core/path_geometry.h"

namespace carbench::control {
namespace {

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& what) {
  throw core::ConfigError(fmt::format("{}: {} {}", source, key, what));
}

std::string shortDump(const core::Json& j) {
  std::string s = j.dump();
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

std::vector<LookaheadBreakpoint> parseTable(const core::Json& j, const std::string& source, const std::string& key) {
  if (!j.is_array() || j.empty()) fail(source, key, "must be a non-empty array of [v, L] pairs (m/s, m), got " + shortDump(j));
  std::vector<LookaheadBreakpoint> table;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string item = fmt::format("{}[{}]", key, i);
    const auto& row = j[i];
    if (!row.is_array() || row.size() != 2 || !row[0].is_number() || !row[1].is_number()) {
      fail(source, item, "must be a pair [v, L] of numbers (m/s, m), got " + shortDump(row));
    }
    const LookaheadBreakpoint b{row[0].get<double>(), row[1].get<double>()};
    if (!std::isfinite(b.v) || b.v < 0.0) fail(source, item, fmt::format("speed {} must be >= 0 m/s", b.v));
    if (!std::isfinite(b.l) || b.l <= 0.0 || b.l > 10.0) fail(source, item, fmt::format("lookahead {} must be in (0, 10] m", b.l));
    if (!table.empty() && b.v <= table.back().v) {
      fail(source, item, fmt::format("speed {} must be greater than the previous breakpoint's {} m/s", b.v, table.back().v));
    }
    table.push_back(b);
  }
  return table;
}

std::vector<double> parsePolynomial(const core::Json& j, const std::string& source, const std::string& key) {
  if (!j.is_array() || j.empty()) fail(source, key, "must be a non-empty array of coefficients [c0, c1, ...], got " + shortDump(j));
  std::vector<double> c;
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_number() || !std::isfinite(j[i].get<double>())) {
      fail(source, fmt::format("{}[{}]", key, i), "must be a finite number, got " + shortDump(j[i]));
    }
    c.push_back(j[i].get<double>());
  }
  return c;
}

}  // namespace

void PurePursuitParams::validate(const core::ParamCheck& check) const {
  check.notAbove("lookahead_min_m", lookahead_min_m, "lookahead_max_m", lookahead_max_m);
}

LookaheadCurve PurePursuitParams::curve() const {
  LookaheadCurve c;
  c.mode = lookahead.mode;
  c.table = lookahead.table;
  c.polynomial = lookahead.polynomial;
  c.gain_s = lookahead_gain;
  c.min_m = lookahead_min_m;
  c.max_m = lookahead_max_m;
  return c;
}

PurePursuitParams readPurePursuitParams(const core::Json* object, const std::string& source, const std::string& prefix) {
  auto p = core::readComponentParams<PurePursuitParams>(object, source, prefix);
  const core::Json* section = nullptr;
  if (object != nullptr) {
    if (auto it = object->find("lookahead"); it != object->end()) section = &*it;  // an object: checked by the reader
  }
  const std::string table_key = prefix + "lookahead.table";
  const std::string poly_key = prefix + "lookahead.polynomial";
  if (section != nullptr) {
    if (auto it = section->find("table"); it != section->end()) p.lookahead.table = parseTable(*it, source, table_key);
    if (auto it = section->find("polynomial"); it != section->end()) p.lookahead.polynomial = parsePolynomial(*it, source, poly_key);
  }
  if (p.lookahead.mode == LookaheadCurve::Mode::kTable && p.lookahead.table.empty()) {
    fail(source, table_key, "is required when lookahead.mode is \"table\" (e.g. [[0.1, 0.15], [0.6, 0.36]])");
  }
  if (p.lookahead.mode == LookaheadCurve::Mode::kPolynomial && p.lookahead.polynomial.empty()) {
    fail(source, poly_key, "is required when lookahead.mode is \"polynomial\" (e.g. [0.1, 0.5])");
  }
  return p;
}

core::Json toJson(const PurePursuitParams& params) {
  core::Json out = core::toJson(params);
  if (!params.lookahead.table.empty()) {
    core::Json t = core::Json::array();
    for (const auto& b : params.lookahead.table) t.push_back({b.v, b.l});
    out["lookahead"]["table"] = t;
  }
  if (!params.lookahead.polynomial.empty()) out["lookahead"]["polynomial"] = params.lookahead.polynomial;
  return out;
}

PurePursuit::PurePursuit(const PurePursuitParams& params)
    : PathTracker(params.tracking), params_(params), curve_(params.curve()) {}

double PurePursuit::steer(const TrackingState& st) {
  const double speed = params_.lookahead_speed == LookaheadSpeed::kEstimate ? std::abs(st.input->v) : st.v_ref;
  const double l = lookaheadDistance(curve_, speed);
  const double s_goal = st.projection.s + l;
  const core::Path& p = path();
  core::Pose2 goal;
  if (s_goal <= p.length()) {
    const core::PathPoint g = core::interpolateAtS(p, s_goal, st.projection.segment);
    goal = {g.x, g.y, g.yaw};
  } else {
    // Beyond the end the path continues straight along its last heading, so the goal never
    // collapses onto the car as it reaches the end.
    const auto& e = p.points.back();
    const double extra = s_goal - p.length();
    goal = {e.x + extra * std::cos(e.yaw), e.y + extra * std::sin(e.yaw), e.yaw};
  }
  debug_.lookahead = goal;
  const core::Pose2 rel = st.pose.between(goal);
  const double kappa_pp = purePursuitCurvature(rel.x, rel.y);
  if (!params_.curvature_feedforward) return st.v * kappa_pp;
  const core::Pose2 on_path{st.projection.x, st.projection.y, st.projection.yaw};
  const core::Pose2 rel_on = on_path.between(goal);
  const double kappa_path = curvatureAhead(st, params_.curvature_preview_s);
  return purePursuitFeedForwardOmega(st.v, kappa_pp, purePursuitCurvature(rel_on.x, rel_on.y), kappa_path,
                                     params_.feedforward_gain);
}

}  // namespace carbench::control
