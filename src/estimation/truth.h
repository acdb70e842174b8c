// "truth": returns the ground truth (for testing controllers with a perfect estimate). It is
// the only estimator that receives GroundTruth messages.
#pragma once

#include "core/messages.h"
#include "core/params.h"
#include "estimation/estimator.h"

namespace carbench::estimation {

struct TruthParams {
  bool predict = true;
  double max_prediction_s = 0.2;

  template <class V>
  void visit(V& v) {
    v.flag("predict", predict, "predict the last truth sample forward to `now` along its arc (truth comes at 100 Hz)");
    v.num("max_prediction_s", max_prediction_s, {.unit = "s", .min = 0.0, .max = 5.0, .doc = "predict at most this far past the last truth sample"});
  }
};

class TruthEstimator final : public Estimator {
 public:
  explicit TruthEstimator(const TruthParams& params = {}) : params_(params) {}
  void reset(const core::Pose2& initial_pose, double stamp) override;
  void onGroundTruth(const core::GroundTruth& msg) override;
  // Frame kMap: the truth is the world frame. Covariances are zero except the model's
  // lateral-velocity term.
  core::Odometry estimate(double now) const override;
  bool wantsGroundTruth() const override { return true; }

 private:
  TruthParams params_;
  core::Pose2 pose_;
  double stamp_ = 0.0;
  double vx_ = 0.0, vy_ = 0.0, wz_ = 0.0;
};

}  // namespace carbench::estimation
