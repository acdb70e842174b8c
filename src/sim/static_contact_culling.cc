#include "sim/static_contact_culling.h"

#include <algorithm>
#include <cmath>

#include "sim/world_geoms.h"

namespace carbench::sim {
namespace {

// How far the car's root may move between two refreshes (m). A refresh costs one distance per
// static geom; 0.25 m is 250 physics steps at 1 m/s.
constexpr double kSlack = 0.25;
// Rounding allowance on top of the exact bound (m).
constexpr double kRoundoff = 1e-6;

double norm3(const mjtNum* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// The farthest any point of a geom of body `b`'s subtree root chain can be from the car root's
// origin: body offsets plus twice each joint anchor (a joint rotates its body about the anchor),
// whatever the joint angles. Negative when a joint could translate the body (slide, free).
double chainReach(const mjModel* m, int b, int car_root) {
  double reach = 0.0;
  for (; b != car_root; b = m->body_parentid[b]) {
    reach += norm3(m->body_pos + 3 * b);
    for (int i = 0; i < m->body_jntnum[b]; ++i) {
      const int j = m->body_jntadr[b] + i;
      if (m->jnt_type[j] == mjJNT_SLIDE || m->jnt_type[j] == mjJNT_FREE) return -1.0;
      reach += 2 * norm3(m->jnt_pos + 3 * j);
    }
  }
  return reach;
}

// Every car geom's bounding sphere lies within this distance of the root's origin; negative when
// no bound holds.
double carReach(const mjModel* m, int car_root) {
  double reach = 0.0;
  for (int g = 0; g < m->ngeom; ++g) {
    const int b = m->geom_bodyid[g];
    if (m->body_rootid[b] != car_root) continue;
    const double chain = chainReach(m, b, car_root);
    if (chain < 0) return -1.0;
    reach = std::max(reach, chain + norm3(m->geom_pos + 3 * g) + m->geom_rbound[g]);
  }
  return reach;
}

// True when something besides the car and the static world can move: the bound covers the car only.
bool otherMovingBodies(const mjModel* m, int car_root) {
  if (m->nmocap > 0) return true;
  for (int b = 1; b < m->nbody; ++b) {
    if (m->body_weldid[b] != 0 && m->body_rootid[b] != car_root) return true;
  }
  return false;
}

double largestMargin(const mjModel* m) {
  double margin = m->opt.o_margin;
  for (int g = 0; g < m->ngeom; ++g) margin = std::max(margin, m->geom_margin[g]);
  return margin;
}

// A static geom the car could collide with and whose extent MuJoCo bounds by a sphere.
bool cullable(const mjModel* m, int g) {
  const bool bounded = m->geom_type[g] != mjGEOM_PLANE && m->geom_type[g] != mjGEOM_HFIELD && m->geom_rbound[g] > 0;
  const bool collides = m->geom_contype[g] != 0 || m->geom_conaffinity[g] != 0;
  return isStaticGeom(m, g) && bounded && collides;
}

}  // namespace

StaticContactCuller::StaticContactCuller(mjModel* m, const mjData* d, int car_root, int car_root_qpos)
    : root_qpos_(car_root_qpos) {
  const double reach = carReach(m, car_root);
  if (reach < 0 || otherMovingBodies(m, car_root)) return;
  const double margin = largestMargin(m);
  for (int g = 0; g < m->ngeom; ++g) {
    if (!cullable(m, g)) continue;
    const double r = m->geom_rbound[g] + reach + margin + kSlack + kRoundoff;
    statics_.push_back({g, m->geom_contype[g], m->geom_conaffinity[g],
                        {d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]}, r * r});
  }
  active_ = !statics_.empty();
}

void StaticContactCuller::update(mjModel* m, const mjData* d) {
  if (!active_) return;
  const mjtNum* q = d->qpos + root_qpos_;
  const std::array<double, 3> root{q[0], q[1], q[2]};
  const double dx = root[0] - refreshed_at_[0], dy = root[1] - refreshed_at_[1], dz = root[2] - refreshed_at_[2];
  if (refreshed_ && dx * dx + dy * dy + dz * dz <= kSlack * kSlack) return;
  refresh(m, root);
}

void StaticContactCuller::refresh(mjModel* m, const std::array<double, 3>& root) {
  on_ = 0;
  for (const Static& s : statics_) {
    const double dx = s.pos[0] - root[0], dy = s.pos[1] - root[1], dz = s.pos[2] - root[2];
    const bool on = dx * dx + dy * dy + dz * dz <= s.reach2;
    m->geom_contype[s.geom] = on ? s.contype : 0;
    m->geom_conaffinity[s.geom] = on ? s.conaffinity : 0;
    on_ += on ? 1 : 0;
  }
  refreshed_at_ = root;
  refreshed_ = true;
}

void StaticContactCuller::disable(mjModel* m) {
  for (const Static& s : statics_) {
    m->geom_contype[s.geom] = s.contype;
    m->geom_conaffinity[s.geom] = s.conaffinity;
  }
  active_ = false;
}

}  // namespace carbench::sim
