// Where the lidar was when it measured: its true world pose at every physics step of the last
// second, so that a scan — delivered a scan period plus the latency (0.1-0.2 s) after its first
// beam — is drawn from where each beam was cast, not from where the car is when the frame is
// rendered (in a turn that put the hits up to 0.4 m off the walls). A beam is cast on the state
// of the last physics step at or before its time (sim/lidar.h), and so is it placed here.
#pragma once

#include <array>
#include <deque>
#include <optional>
#include <vector>

#include "core/messages.h"
#include "core/time.h"
#include "render/overlays.h"

namespace carbench::render {

// A rigid pose: position and row-major rotation (MuJoCo's site_xpos / site_xmat layout).
struct Pose3 {
  Point3 p;
  std::array<double, 9> R{1, 0, 0, 0, 1, 0, 0, 0, 1};
  Point3 apply(double x, double y, double z) const {
    return {p.x + R[0] * x + R[1] * y + R[2] * z, p.y + R[3] * x + R[4] * y + R[5] * z,
            p.z + R[6] * x + R[7] * y + R[8] * z};
  }
};

// The true car pose (the free body's position and orientation) as a Pose3.
Pose3 carPose(const core::GroundTruth& truth);
// `site` (a world pose) in the frame of `car`: the lidar's mount on the car.
Pose3 relativePose(const Pose3& car, const Pose3& site);
// `a` then `b` (b given in a's frame).
Pose3 compose(const Pose3& a, const Pose3& b);

// The lidar's true world pose over the last `keep_ns` of simulated time, one entry per step.
class LidarTrack {
 public:
  explicit LidarTrack(core::Nanos keep_ns = core::kNanosPerSecond) : keep_(keep_ns) {}
  // The lidar site in the car's frame (rigid; measured once from the model).
  void setMount(const Pose3& mount) { mount_ = mount; }
  // The state at simulated time `now` (after a physics step).
  void add(core::Nanos now, const core::GroundTruth& truth);
  // The lidar pose of the last step at or before `t`; nullopt when `t` is older than the track.
  std::optional<Pose3> at(core::Nanos t) const;

 private:
  core::Nanos keep_;
  Pose3 mount_;
  std::deque<std::pair<core::Nanos, Pose3>> poses_;
};

// A scan as drawn: the finite ranges as world points, each from the lidar pose at its beam's
// time, and the lidar's position at the scan's stamp (where the beams are drawn from).
struct PlacedScan {
  Point3 origin;
  std::vector<Point3> hits;
};

// Places `scan` with the poses of `track`; beams whose time the track no longer holds are left
// out. nullopt when the track does not hold the scan's stamp.
std::optional<PlacedScan> placeScan(const core::LaserScan& scan, const LidarTrack& track);

}  // namespace carbench::render
