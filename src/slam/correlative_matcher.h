// Correlative scan matching (Olson, "Real-time correlative scan matching", ICRA 2009; Hess et
// al., "Real-time loop closure in 2D lidar SLAM", ICRA 2016): the pose in a search window that
// maximizes the mean likelihood of the scan's points in a grid built from the target points,
// found by branch and bound over a stack of max-pooled grids, so the answer is the window's exact
// best (at the grid's resolution) without scoring every pose.
//
// Used twice: by the front end, to bring a scan into ICP's basin when the odometry is poor or the
// turn between scans is large, and by loop closure, where a wide window over a submap is searched
// and a symmetric corridor cannot fool a local optimizer because there is none.
#pragma once

#include <vector>

#include "core/se2.h"
#include "slam/icp.h"

namespace carbench::slam {

struct CorrelativeParams {
  double resolution_m = 0.05;  // grid cell and translation step
  double sigma_m = 0.1;        // likelihood kernel: exp(-d^2 / (2 sigma^2)) of the distance d to the nearest target point
  // Prior on the guess (Cartographer's real-time matcher): a pose's score is multiplied by
  // exp(-(translation_cost * |t| + rotation_cost * |yaw|)^2), t and yaw its offset from the
  // guess, so where the scan alone cannot tell (along a corridor) the guess wins.
  double translation_cost_per_m = 0.0;
  double rotation_cost_per_rad = 0.0;
  template <class V>
  void visit(V& v) {
    v.num("resolution_m", resolution_m, {.unit = "m", .min = 0.01, .max = 1.0, .doc = "likelihood grid cell and translation step"});
    v.num("sigma_m", sigma_m, {.unit = "m", .min = 0.005, .max = 1.0, .doc = "likelihood kernel width around target points"});
    v.num("translation_cost_per_m", translation_cost_per_m, {.unit = "1/m", .min = 0.0, .max = 100.0, .doc = "prior on the guess: score x exp(-(this x offset + rotation_cost_per_rad x turn)^2), so an unconstrained direction stays at the guess"});
    v.num("rotation_cost_per_rad", rotation_cost_per_rad, {.unit = "1/rad", .min = 0.0, .max = 100.0, .doc = "prior on the guess, per radian of turn away from it"});
  }
};

struct SearchWindow {
  double linear_m = 0.3;     // +- in x and y around the guess
  double angular_rad = 0.3;  // +- around the guess's yaw
};

struct CorrelativeResult {
  core::Pose2 pose;    // source -> target frame
  double score = 0.0;  // mean likelihood of the source points times the prior factor, 0..1
  bool found = false;  // a pose scored above min_score
  long scored = 0;     // candidates scored, all levels (the work done)
};

// The target as a likelihood grid with max-pooled copies for branch and bound. `levels` pooled
// grids cover translation blocks of 2, 4, ... 2^levels cells; a wider search window wants more.
class CorrelativeGrid {
 public:
  CorrelativeGrid(const Points2& target, const CorrelativeParams& params, int levels);

  // Best pose within `window` of `guess` (source points in their own frame). Points falling
  // outside the grid score 0. Deterministic: ties go to the first pose in search order. Poses
  // scoring at most `min_score` are pruned: if none is better, found is false, the pose `guess`
  // and the score 0.
  CorrelativeResult match(const Points2& source, const core::Pose2& guess, const SearchWindow& window,
                          double min_score = 0.0) const;
  // Mean likelihood of `source` placed at `pose`.
  double score(const Points2& source, const core::Pose2& pose) const;
  // Pooled levels for a +-window_m search: the coarsest block covers the window's half width.
  static int levelsFor(double window_m, double resolution_m);
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  struct Rotated;
  void buildLikelihood(const Points2& target);
  void buildPooled(int levels);
  Rotated place(const Points2& source, const core::Pose2& pose) const;
  double blockScore(const Rotated& r, int level, int dx, int dy) const;
  double prior(int level, int dx, int dy, int window, double turn_rad) const;

  CorrelativeParams params_;
  double origin_x_ = 0.0, origin_y_ = 0.0;  // world position of cell (0, 0)'s corner
  int width_ = 0, height_ = 0;
  std::vector<std::vector<float>> grids_;  // [0]: likelihood; [d]: max over 2^d x 2^d cells from (ix, iy) up
};

}  // namespace carbench::slam
