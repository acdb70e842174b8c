// Relations from a corrected ("reference") CARMEN log, after Kuemmerle et al., "On measuring the
// accuracy of SLAM algorithms" (Autonomous Robots, 2009), and the precision of loop closures
// against the same reference. Pure functions over logs already read; no files.
//
// A corrected log (the Radish / Freiburg "*-corrected.log") repeats a subset of a raw log's
// FLASER scans with SLAM-corrected poses. Each reference scan is first matched to its raw scan,
// so that every reference pose is stamped with the raw scan's stamp (the ipc_timestamp, the time
// `carbench slam` writes in trajectory.tum). Two ways of matching are tried:
//   - logger stamp: the raw scan whose logger_timestamp is nearest, within a tolerance (5 ms);
//   - ranges: the raw scan with an identical range vector (the first one not matched yet).
// The one that matches more reference scans is used (the logger stamp on a tie), and the counts
// of both are reported: the Intel and FR079 corrected logs keep the logger stamps, the CSAIL one
// does not (its stamps are printed with six significant digits), so it matches by ranges.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/angles.h"
#include "slam/carmen.h"
#include "slam/trajectory_metrics.h"

namespace carbench::slam {

enum class MatchMethod { kLoggerStamp, kRanges };
std::string matchMethodName(MatchMethod m);  // "logger_stamp" | "ranges"

struct ReferenceMatchOptions {
  double stamp_tolerance_s = 0.005;  // logger-stamp matching: |raw - reference| at most this
};

struct ReferenceMatch {
  MatchMethod method = MatchMethod::kLoggerStamp;
  // The corrected pose (FLASER x y theta) of each matched reference scan, stamped with its raw
  // scan's stamp, in time order.
  std::vector<StampedPose> poses;
  int reference_scans = 0;
  int matched = 0;    // = poses.size()
  int unmatched = 0;  // reference_scans - matched
  int matched_by_stamp = 0;   // what each method matched on its own
  int matched_by_ranges = 0;
  int stamp_range_mismatches = 0;  // logger-stamp matches whose ranges differ (0 on a clean pair)
};

ReferenceMatch matchReference(const CarmenLog& raw, const CarmenLog& corrected, const ReferenceMatchOptions& options = {});

// Local relations: each matched reference pose with the next one (the pairs nearby in time and
// travel that score the local consistency).
std::vector<Relation> localRelations(const std::vector<StampedPose>& reference);

// Global relations: `pairs` distinct pairs (i < j) of reference poses drawn across the whole
// trajectory by std::mt19937_64 seeded with `seed`, index = rng() % n (the standard fixes that
// engine's sequence, so the same log gives the same relations on every platform). Fewer when the
// reference has fewer distinct pairs.
std::vector<Relation> globalRelations(const std::vector<StampedPose>& reference, int pairs = 2000,
                                      std::uint64_t seed = 2009);

// Loop-closure precision: a closure is correct when its measured relative pose agrees with the
// reference motion between its two stamps within both thresholds. The reference pose at a stamp
// without a reference scan is the nearest reference pose (within max_reference_gap_s) chained with
// the trajectory's own motion from that reference scan's stamp to the closure's stamp; a closure
// with no reference pose within the gap at either end (or a stamp outside the trajectory) is
// skipped and counted.
struct LoopPrecisionOptions {
  double max_trans_m = 0.2;
  double max_rot_rad = core::degToRad(2.0);
  double max_reference_gap_s = 2.0;
};

struct LoopPrecision {
  int correct = 0;
  int wrong = 0;
  int skipped = 0;
  double trans_mean_m = 0.0;  // mean error of the evaluated closures
  double rot_mean_rad = 0.0;
  int evaluated() const { return correct + wrong; }
  double precision() const { return evaluated() > 0 ? static_cast<double>(correct) / evaluated() : 0.0; }
};

// The reference pose at `t` as described above; false when there is none.
bool referencePoseAt(const std::vector<StampedPose>& reference, const std::vector<StampedPose>& trajectory, double t,
                     double max_reference_gap_s, core::Pose2* out);

LoopPrecision evaluateLoops(const std::vector<LoopRecord>& loops, const std::vector<StampedPose>& reference,
                            const std::vector<StampedPose>& trajectory, const LoopPrecisionOptions& options = {});

}  // namespace carbench::slam
