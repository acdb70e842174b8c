#include "planning/trajectory.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <stdexcept>

#include <fmt/format.h>

#include "core/error.h"
#include "planning/segment_chain.h"
#include "planning/waypoint_spline.h"

namespace carbench::planning {
namespace {

// A path with more samples than this is a typo (a length in mm), not a scenario: 50 km at the
// default 5 cm spacing. (At 1e7, a fuzzed figure eight of radius 65536 m, 8.2 million samples,
// took 10 s of CPU to validate.)
constexpr double kMaxSamples = 1e6;

std::string describe(const core::Json& j) {
  std::string s = j.dump();
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return fmt::format("{} {}", j.type_name(), s);
}

// Parsing of the hand-read parts of a path object, with errors "<source>: <key> <what>".
class Parser {
 public:
  explicit Parser(const std::string& source) : source_(source) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw core::ConfigError(fmt::format("{}: {} {}", source_, key, what));
  }

  // Every key of `object` must be in `allowed`.
  void onlyKeys(const core::Json& object, const std::string& where, std::initializer_list<const char*> allowed,
                const char* what) const {
    for (const auto& item : object.items()) {
      const std::string& key = item.key();
      if (std::find_if(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; }) == allowed.end()) {
        fail(where + "." + key, fmt::format("is not a key of {} (keys: {})", what, fmt::join(allowed, ", ")));
      }
    }
  }

  double number(const core::Json& object, const std::string& where, const char* key, const char* what) const {
    const std::string full = where + "." + key;
    const auto it = object.find(key);
    if (it == object.end()) fail(full, fmt::format("is required for {}", what));
    if (!it->is_number()) fail(full, "must be a number, got " + describe(*it));
    const double v = it->get<double>();
    if (!std::isfinite(v)) fail(full, "must be finite");
    return v;
  }

  const core::Json& object(const core::Json& j, const std::string& where, const char* what) const {
    if (!j.is_object()) fail(where, fmt::format("must be {}, got {}", what, describe(j)));
    return j;
  }

  core::Pose2 pose(const core::Json& j, const std::string& where) const {
    object(j, where, "a pose object {\"x\": m, \"y\": m, \"yaw\": rad}");
    onlyKeys(j, where, {"x", "y", "yaw"}, "a pose");
    return {number(j, where, "x", "a pose"), number(j, where, "y", "a pose"), number(j, where, "yaw", "a pose")};
  }

  Segment segment(const core::Json& j, const std::string& where) const {
    object(j, where, "a segment object {\"type\": \"line\" | \"arc\" | \"sine\", ...}");
    Segment s;
    const auto type = j.find("type");
    if (type == j.end()) fail(where + ".type", "is required (line, arc or sine)");
    if (!type->is_string()) fail(where + ".type", "must be a string, got " + describe(*type));
    s.type = type->get<std::string>();
    if (s.type == "line") {
      onlyKeys(j, where, {"type", "length_m"}, "a line segment");
      s.length_m = number(j, where, "length_m", "a line segment");
    } else if (s.type == "arc") {
      onlyKeys(j, where, {"type", "radius_m", "angle_rad"}, "an arc segment");
      s.radius_m = number(j, where, "radius_m", "an arc segment");
      s.angle_rad = number(j, where, "angle_rad", "an arc segment");
    } else if (s.type == "sine") {
      onlyKeys(j, where, {"type", "length_m", "amplitude_m", "wavelength_m"}, "a sine segment");
      s.length_m = number(j, where, "length_m", "a sine segment");
      s.amplitude_m = number(j, where, "amplitude_m", "a sine segment");
      s.wavelength_m = number(j, where, "wavelength_m", "a sine segment");
    }
    if (const SegmentProblem problem = checkSegment(s); !problem.key.empty()) fail(where + "." + problem.key, problem.what);
    return s;
  }

 private:
  const std::string& source_;
};

}  // namespace

PathSpec readPathSpec(const core::Json& object, const std::string& source, const std::string& prefix) {
  const std::string where = prefix.empty() ? std::string("path") : prefix.substr(0, prefix.size() - 1);
  const std::string dot = prefix.empty() ? std::string() : prefix;
  PathSpec spec;
  {
    core::JsonReader reader(&object, source, prefix);  // throws unless `object` is an object
    spec.params.visit(reader);
    reader.ignore("start");
    reader.ignore("segments");
    reader.ignore("waypoints");
    reader.finish();
  }
  const Parser parse(source);
  const auto segments = object.find("segments");
  const auto waypoints = object.find("waypoints");
  const auto start = object.find("start");
  const bool has_segments = segments != object.end();
  const bool has_waypoints = waypoints != object.end();
  if (has_segments && has_waypoints) {
    parse.fail(where, "has both segments and waypoints; give one of them");
  }
  if (!has_segments && !has_waypoints) {
    parse.fail(where, "needs either segments (with an optional start pose) or waypoints");
  }
  double estimated_length = 0.0;
  if (has_segments) {
    if (start != object.end()) spec.start = parse.pose(*start, dot + "start");
    const std::string key = dot + "segments";
    if (!segments->is_array()) parse.fail(key, "must be an array of segment objects, got " + describe(*segments));
    if (segments->empty()) parse.fail(key, "must not be empty");
    for (std::size_t i = 0; i < segments->size(); ++i) {
      spec.segments.push_back(parse.segment((*segments)[i], fmt::format("{}[{}]", key, i)));
      const Segment& s = spec.segments.back();
      // An upper bound of the arc length that needs no elliptic integral.
      estimated_length += s.type == "arc" ? s.radius_m * std::abs(s.angle_rad)
                          : s.type == "sine"
                              ? s.length_m * std::hypot(1.0, 2.0 * core::kPi * s.amplitude_m / s.wavelength_m)
                              : s.length_m;
    }
  } else {
    if (start != object.end()) {
      parse.fail(dot + "start", "is only used with segments (a waypoint path starts at its first waypoint)");
    }
    const std::string key = dot + "waypoints";
    if (!waypoints->is_array()) parse.fail(key, "must be an array of pose objects, got " + describe(*waypoints));
    if (waypoints->size() < 2) parse.fail(key, fmt::format("needs at least 2 waypoints, got {}", waypoints->size()));
    for (std::size_t i = 0; i < waypoints->size(); ++i) {
      spec.waypoints.push_back(parse.pose((*waypoints)[i], fmt::format("{}[{}]", key, i)));
      if (i == 0) continue;
      const core::Pose2& a = spec.waypoints[i - 1];
      const core::Pose2& b = spec.waypoints[i];
      const double chord = std::hypot(b.x - a.x, b.y - a.y);
      if (chord < 1e-6) parse.fail(fmt::format("{}[{}]", key, i), fmt::format("is at the same position as {}[{}]", key, i - 1));
      estimated_length += chord * 0.5 * core::kPi;  // a leg is at most about a half circle on its chord
    }
  }
  if (estimated_length / spec.params.ds_m > kMaxSamples) {
    parse.fail(where, fmt::format("is about {:g} m long, which at {}ds_m = {:g} m would need more than {:g} samples",
                                  estimated_length, dot, spec.params.ds_m, kMaxSamples));
  }
  return spec;
}

double segmentLength(const Segment& segment) {
  if (const SegmentProblem problem = checkSegment(segment); !problem.key.empty()) {
    throw std::invalid_argument(fmt::format("segmentLength: {} {}", problem.key, problem.what));
  }
  if (segment.type == "arc") return segment.radius_m * std::abs(segment.angle_rad);
  if (segment.type == "sine") return SineCurve(segment.amplitude_m, segment.wavelength_m).arcLengthAt(segment.length_m);
  return segment.length_m;
}

core::Path generateFromSegments(const core::Pose2& start, const std::vector<Segment>& segments,
                                const TrajectoryParams& params) {
  const SegmentChain chain(start, segments, params.transition_m);
  core::Path path = chain.sample(params.ds_m);
  assignSpeedProfile(path, params);
  return path;
}

core::Path generateFromWaypoints(const std::vector<core::Pose2>& waypoints, const TrajectoryParams& params) {
  const WaypointSpline spline(waypoints);
  core::Path path = spline.sample(params.ds_m);
  assignSpeedProfile(path, params);
  return path;
}

core::Path generatePath(const PathSpec& spec) {
  if (!spec.segments.empty() && !spec.waypoints.empty()) {
    throw std::invalid_argument("generatePath: the spec has both segments and waypoints");
  }
  if (!spec.segments.empty()) return generateFromSegments(spec.start, spec.segments, spec.params);
  if (!spec.waypoints.empty()) return generateFromWaypoints(spec.waypoints, spec.params);
  throw std::invalid_argument("generatePath: the spec has neither segments nor waypoints");
}

void assignSpeedProfile(core::Path& path, const TrajectoryParams& params) {
  auto& p = path.points;
  if (p.empty()) return;
  const double target = params.target_speed_mps;
  for (auto& point : p) {
    const double k = std::abs(point.kappa);
    double v = target;
    if (k > params.max_curvature) v = std::min(v, target * params.max_curvature / k);
    if (k > 0.0) v = std::min(v, std::sqrt(params.max_lateral_accel_mps2 / k));
    point.v = v;
  }
  // v dv/ds <= a: v^2 may change by at most 2 a ds between samples, in both directions.
  const double two_a = 2.0 * params.max_accel_mps2;
  for (std::size_t i = 1; i < p.size(); ++i) {
    p[i].v = std::min(p[i].v, std::sqrt(p[i - 1].v * p[i - 1].v + two_a * (p[i].s - p[i - 1].s)));
  }
  for (std::size_t i = p.size() - 1; i-- > 0;) {
    p[i].v = std::min(p[i].v, std::sqrt(p[i + 1].v * p[i + 1].v + two_a * (p[i + 1].s - p[i].s)));
  }
  // dt = 2 ds / (v0 + v1): exact for a constant acceleration over the interval.
  p[0].t = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) {
    p[i].t = p[i - 1].t + 2.0 * (p[i].s - p[i - 1].s) / (p[i - 1].v + p[i].v);
  }
}

}  // namespace carbench::planning
