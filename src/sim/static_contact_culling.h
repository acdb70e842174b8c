// An exact broad phase for one car among many static geoms. MuJoCo 2.2.2 pairs the world body
// with every other body and tests each geom pair at every step (mj_collideGeoms: ~100
// instructions even for a pair its contype filter rejects, ~300 to its bounding-sphere test), so
// a world of 55 walls costs the small car more in collision than in everything else.
//
// The culler switches static geoms that are too far from the car to touch it off
// (contype = conaffinity = 0) and back on when the car comes near. "Too far" is strictly beyond
// MuJoCo's own bounding-sphere filter: a switched-off geom is one that mj_collideGeoms would have
// rejected, so the contact list, and the run, are bit-identical.
//
// The bound: every car geom lies within `reach` of the car's root-body origin (a triangle
// inequality over the kinematic chain, whatever the joint angles), and between two refreshes the
// root moves less than `slack`. A static geom s stays on while
//   |xpos_s - root at refresh| <= rbound_s + reach + margin + slack.
// The culler stays off (every geom as the model has it) when the model has other moving bodies,
// mocap bodies, or slide joints in the car, for which that bound does not hold.
#pragma once

#include <array>
#include <vector>

#include <mujoco/mujoco.h>

namespace carbench::sim {

class StaticContactCuller {
 public:
  StaticContactCuller() = default;  // culls nothing
  // `car_root` is the car's root body, whose free joint's position is at qpos[car_root_qpos];
  // `d` holds the static geoms' positions (after mj_forward).
  StaticContactCuller(mjModel* m, const mjData* d, int car_root, int car_root_qpos);

  // Before each mj_step1: switches geoms on or off for the car's position in d->qpos.
  void update(mjModel* m, const mjData* d);
  // Restores every geom's contype and conaffinity and stops culling (tests compare with it).
  void disable(mjModel* m);

  bool active() const { return active_; }
  // Static geoms switched on at the last refresh (for tests and benchmarks).
  int geomsOn() const { return on_; }

 private:
  struct Static {
    int geom;
    int contype, conaffinity;
    std::array<double, 3> pos;
    double reach2;  // (rbound + car reach + margin + slack)^2
  };
  void refresh(mjModel* m, const std::array<double, 3>& root);

  bool active_ = false;
  int root_qpos_ = 0;
  std::vector<Static> statics_;
  std::array<double, 3> refreshed_at_{};
  bool refreshed_ = false;
  int on_ = 0;
};

}  // namespace carbench::sim
