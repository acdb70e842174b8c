#include "slam/reference_relations.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <set>
#include <unordered_map>
#include <utility>

namespace carbench::slam {
namespace {

// For each reference scan, the index of its raw scan, or -1.
using Assignment = std::vector<int>;

int countMatched(const Assignment& a) {
  return static_cast<int>(std::count_if(a.begin(), a.end(), [](int i) { return i >= 0; }));
}

bool sameRanges(const CarmenScan& a, const CarmenScan& b) { return a.scan.ranges == b.scan.ranges; }

// FNV-1a over the bytes of the ranges (exact: the same floats give the same hash).
std::uint64_t rangesHash(const std::vector<float>& ranges) {
  std::uint64_t h = 1469598103934665603ull;
  for (float r : ranges) {
    std::uint32_t bits;
    std::memcpy(&bits, &r, sizeof bits);
    for (int k = 0; k < 4; ++k) {
      h ^= (bits >> (8 * k)) & 0xffu;
      h *= 1099511628211ull;
    }
  }
  return h;
}

// Among the unused raw scans within `tol` of the reference's logger stamp: one with the same
// ranges if any, else the nearest in time.
int bestStampCandidate(const std::vector<std::pair<double, int>>& by_stamp, const CarmenLog& raw, const CarmenScan& ref,
                       double tol, const std::vector<bool>& used) {
  const double t = ref.logger_stamp;
  auto it = std::lower_bound(by_stamp.begin(), by_stamp.end(), std::make_pair(t - tol - 1e-9, -1));
  int best = -1;
  double best_dt = 0.0;
  bool best_same = false;
  for (; it != by_stamp.end() && it->first <= t + tol + 1e-9; ++it) {
    if (used[static_cast<std::size_t>(it->second)]) continue;
    const bool same = sameRanges(raw.scans[static_cast<std::size_t>(it->second)], ref);
    const double dt = std::abs(it->first - t);
    if (best < 0 || (same && !best_same) || (same == best_same && dt < best_dt)) {
      best = it->second;
      best_dt = dt;
      best_same = same;
    }
  }
  return best;
}

Assignment matchByLoggerStamp(const CarmenLog& raw, const CarmenLog& corrected, double tol, int* range_mismatches) {
  std::vector<std::pair<double, int>> by_stamp;
  for (std::size_t i = 0; i < raw.scans.size(); ++i) {
    if (std::isfinite(raw.scans[i].logger_stamp)) by_stamp.emplace_back(raw.scans[i].logger_stamp, static_cast<int>(i));
  }
  std::sort(by_stamp.begin(), by_stamp.end());
  Assignment out(corrected.scans.size(), -1);
  std::vector<bool> used(raw.scans.size(), false);
  *range_mismatches = 0;
  for (std::size_t k = 0; k < corrected.scans.size(); ++k) {
    const CarmenScan& ref = corrected.scans[k];
    if (!std::isfinite(ref.logger_stamp)) continue;
    const int i = bestStampCandidate(by_stamp, raw, ref, tol, used);
    if (i < 0) continue;
    out[k] = i;
    used[static_cast<std::size_t>(i)] = true;
    *range_mismatches += sameRanges(raw.scans[static_cast<std::size_t>(i)], ref) ? 0 : 1;
  }
  return out;
}

Assignment matchByRanges(const CarmenLog& raw, const CarmenLog& corrected) {
  std::unordered_map<std::uint64_t, std::vector<int>> by_hash;
  for (std::size_t i = 0; i < raw.scans.size(); ++i) by_hash[rangesHash(raw.scans[i].scan.ranges)].push_back(static_cast<int>(i));
  Assignment out(corrected.scans.size(), -1);
  std::vector<bool> used(raw.scans.size(), false);
  for (std::size_t k = 0; k < corrected.scans.size(); ++k) {
    const auto found = by_hash.find(rangesHash(corrected.scans[k].scan.ranges));
    if (found == by_hash.end()) continue;
    for (int i : found->second) {
      const auto ui = static_cast<std::size_t>(i);
      if (used[ui] || !sameRanges(raw.scans[ui], corrected.scans[k])) continue;
      out[k] = i;
      used[ui] = true;
      break;
    }
  }
  return out;
}

std::vector<StampedPose> matchedPoses(const CarmenLog& raw, const CarmenLog& corrected, const Assignment& a) {
  std::vector<StampedPose> out;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k] >= 0) out.push_back({raw.scans[static_cast<std::size_t>(a[k])].scan.stamp, corrected.scans[k].laser_pose});
  }
  std::stable_sort(out.begin(), out.end(), [](const StampedPose& x, const StampedPose& y) { return x.t < y.t; });
  return out;
}

Relation relationBetween(const StampedPose& a, const StampedPose& b) { return {a.t, b.t, a.pose.between(b.pose)}; }

// The reference pose nearest in time to `t`, or nullptr when none is within `max_gap_s`.
const StampedPose* nearestReference(const std::vector<StampedPose>& reference, double t, double max_gap_s) {
  auto it = std::lower_bound(reference.begin(), reference.end(), t, [](const StampedPose& p, double v) { return p.t < v; });
  const StampedPose* best = nullptr;
  if (it != reference.end()) best = &*it;
  if (it != reference.begin() && (!best || t - (it - 1)->t < best->t - t)) best = &*(it - 1);
  if (!best || std::abs(best->t - t) > max_gap_s) return nullptr;
  return best;
}

}  // namespace

std::string matchMethodName(MatchMethod m) { return m == MatchMethod::kLoggerStamp ? "logger_stamp" : "ranges"; }

ReferenceMatch matchReference(const CarmenLog& raw, const CarmenLog& corrected, const ReferenceMatchOptions& options) {
  ReferenceMatch m;
  const Assignment by_stamp = matchByLoggerStamp(raw, corrected, options.stamp_tolerance_s, &m.stamp_range_mismatches);
  const Assignment by_ranges = matchByRanges(raw, corrected);
  m.matched_by_stamp = countMatched(by_stamp);
  m.matched_by_ranges = countMatched(by_ranges);
  m.method = m.matched_by_stamp >= m.matched_by_ranges ? MatchMethod::kLoggerStamp : MatchMethod::kRanges;
  m.poses = matchedPoses(raw, corrected, m.method == MatchMethod::kLoggerStamp ? by_stamp : by_ranges);
  m.reference_scans = static_cast<int>(corrected.scans.size());
  m.matched = static_cast<int>(m.poses.size());
  m.unmatched = m.reference_scans - m.matched;
  return m;
}

std::vector<Relation> localRelations(const std::vector<StampedPose>& reference) {
  std::vector<Relation> out;
  for (std::size_t i = 1; i < reference.size(); ++i) out.push_back(relationBetween(reference[i - 1], reference[i]));
  return out;
}

std::vector<Relation> globalRelations(const std::vector<StampedPose>& reference, int pairs, std::uint64_t seed) {
  std::vector<Relation> out;
  const std::uint64_t n = reference.size();
  if (n < 2 || pairs <= 0) return out;
  const std::uint64_t all = n * (n - 1) / 2;
  if (static_cast<std::uint64_t>(pairs) >= all) {  // every pair, in order
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) out.push_back(relationBetween(reference[i], reference[j]));
    }
    return out;
  }
  std::mt19937_64 rng(seed);
  std::set<std::pair<std::uint64_t, std::uint64_t>> seen;
  while (out.size() < static_cast<std::size_t>(pairs)) {
    std::uint64_t i = rng() % n, j = rng() % n;
    if (i == j) continue;
    if (i > j) std::swap(i, j);
    if (!seen.insert({i, j}).second) continue;
    out.push_back(relationBetween(reference[i], reference[j]));
  }
  return out;
}

bool referencePoseAt(const std::vector<StampedPose>& reference, const std::vector<StampedPose>& trajectory, double t,
                     double max_reference_gap_s, core::Pose2* out) {
  const StampedPose* ref = nearestReference(reference, t, max_reference_gap_s);
  if (!ref) return false;
  if (std::abs(ref->t - t) < 1e-6) {
    *out = ref->pose;
    return true;
  }
  // Chain the trajectory's own short motion from the reference scan to t.
  core::Pose2 at_ref, at_t;
  if (!interpolatePose(trajectory, ref->t, &at_ref) || !interpolatePose(trajectory, t, &at_t)) return false;
  *out = ref->pose.compose(at_ref.between(at_t));
  return true;
}

LoopPrecision evaluateLoops(const std::vector<LoopRecord>& loops, const std::vector<StampedPose>& reference,
                            const std::vector<StampedPose>& trajectory, const LoopPrecisionOptions& options) {
  LoopPrecision p;
  double sum_t = 0.0, sum_r = 0.0;
  for (const auto& l : loops) {
    core::Pose2 a, b;
    if (!referencePoseAt(reference, trajectory, l.t_from, options.max_reference_gap_s, &a) ||
        !referencePoseAt(reference, trajectory, l.t_to, options.max_reference_gap_s, &b)) {
      ++p.skipped;
      continue;
    }
    const core::Pose2 err = a.between(b).between(l.measurement);
    const double et = std::hypot(err.x, err.y), er = std::abs(err.yaw);
    sum_t += et;
    sum_r += er;
    (et <= options.max_trans_m && er <= options.max_rot_rad ? p.correct : p.wrong) += 1;
  }
  if (p.evaluated() > 0) {
    p.trans_mean_m = sum_t / p.evaluated();
    p.rot_mean_rad = sum_r / p.evaluated();
  }
  return p;
}

}  // namespace carbench::slam
