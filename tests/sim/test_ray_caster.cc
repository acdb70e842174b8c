// The lidar's ray caster (sim/ray_caster.h) against plain mj_ray: bit-identical distances and
// the same geom for every ray, in a model built to exercise each of mj_ray's rules (groups,
// invisible geoms, the excluded body, planes, height fields, meshes, moving and mocap bodies,
// ties), in every shipped and generated world at many car poses (tilted, too), and through
// LidarSensor's scans with noise.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <set>
#include <sstream>

#include "core/angles.h"
#include "core/random.h"
#include "fixture.h"
#include "sim/lidar.h"
#include "sim/ray_caster.h"
#include "sim/world_geoms.h"

namespace carbench::sim {
namespace {

namespace fs = std::filesystem;

// The lidar's groups: every group but the car's.
constexpr std::array<mjtByte, mjNGROUP> kLidarGroups = [] {
  std::array<mjtByte, mjNGROUP> groups{};
  groups.fill(1);
  groups[kCarGeomGroup] = 0;
  return groups;
}();

struct Box3 {
  double lo[3], hi[3];
};

// Casts rays both ways and keeps count; the first few differences are kept for the message.
class Comparison {
 public:
  Comparison(const mjModel* m, int bodyexclude) : m_(m), bodyexclude_(bodyexclude), caster_(m, kLidarGroups.data(), bodyexclude) {}

  RayCaster& caster() { return caster_; }

  void ray(const mjData* d, const double pnt[3], const double vec[3]) {
    int ref_geom = -2, geom = -2;
    const double ref = mj_ray(m_, d, pnt, vec, kLidarGroups.data(), 1, bodyexclude_, &ref_geom);
    const double got = caster_.cast(m_, d, pnt, vec, &geom);
    ++rays_;
    hits_ += ref_geom >= 0;
    worst_ = std::max(worst_, std::abs(got - ref));
    if (std::bit_cast<std::uint64_t>(got) == std::bit_cast<std::uint64_t>(ref) && geom == ref_geom) return;
    if (++mismatches_ <= 5) {
      std::ostringstream out;
      out.precision(17);
      out << "  from (" << pnt[0] << ", " << pnt[1] << ", " << pnt[2] << ") along (" << vec[0] << ", " << vec[1]
          << ", " << vec[2] << "): mj_ray " << ref << " geom " << ref_geom << ", caster " << got << " geom " << geom
          << '\n';
      first_ += out.str();
    }
  }

  // Every ray agreed, and enough of them hit something for that to mean something.
  void expectAllEqual(const std::string& what, double min_hit_fraction) const {
    EXPECT_EQ(mismatches_, 0) << what << ": " << mismatches_ << " of " << rays_ << " rays differ (largest |difference| "
                              << worst_ << " m)\n" << first_;
    EXPECT_LE(worst_, 1e-9) << what;
    EXPECT_GE(hits_, min_hit_fraction * rays_) << what << ": too few rays hit anything to test the culling";
  }

 private:
  const mjModel* m_;
  int bodyexclude_;
  RayCaster caster_;
  int rays_ = 0, hits_ = 0, mismatches_ = 0;
  double worst_ = 0.0;
  std::string first_;
};

// A direction from a mix: anywhere on the sphere, level, slightly tilted, along a grid axis,
// near vertical and vertical (the caster hands the last two to mj_ray).
void randomDirection(core::RandomStream& rng, double v[3]) {
  const double a = rng.uniform(-core::kPi, core::kPi);
  const int kind = static_cast<int>(rng.uniform() * 6);
  double z = 0.0, planar = 1.0;
  switch (kind) {
    case 0: z = rng.uniform(-1.0, 1.0); planar = std::sqrt(1 - z * z); break;
    case 1: break;
    case 2: z = rng.uniform(-0.3, 0.3); break;
    case 3: v[0] = rng.uniform() < 0.5 ? 1.0 : -1.0; v[1] = 0.0; v[2] = rng.uniform(-0.2, 0.2);
            if (rng.uniform() < 0.5) std::swap(v[0], v[1]);
            return;
    case 4: z = rng.uniform() < 0.5 ? 1.0 : -1.0; planar = rng.uniform(0.0, 2e-6); break;
    default: z = rng.uniform() < 0.5 ? 1.0 : -1.0; planar = 0.0; break;
  }
  v[0] = planar * std::cos(a);
  v[1] = planar * std::sin(a);
  v[2] = z;
}

void randomPoint(core::RandomStream& rng, const Box3& box, double p[3]) {
  for (int k = 0; k < 3; ++k) p[k] = rng.uniform(box.lo[k], box.hi[k]);
}

// The static world's extent (obstacle geoms' bounding boxes), at least [-5, 5]^2 x [-0.1, 1].
Box3 worldBox(const mjModel* m, const mjData* d) {
  Box3 box{{-5.0, -5.0, -0.1}, {5.0, 5.0, 1.0}};
  for (int g = 0; g < m->ngeom; ++g) {
    if (!isObstacleGeom(m, g, MovingGeoms::kExclude)) continue;
    double e[3];
    geomHalfExtents(m, d, g, e);
    for (int k = 0; k < 3; ++k) {
      box.lo[k] = std::min(box.lo[k], d->geom_xpos[3 * g + k] - e[k]);
      box.hi[k] = std::max(box.hi[k], d->geom_xpos[3 * g + k] + e[k]);
    }
  }
  return box;
}

class LidarRayCasterTest : public testing::MujocoTest {};

// One geom for each of mj_ray's rules, with the excluded body "excluded".
constexpr const char* kRulesMjcf = R"(
<mujoco model="ray_rules">
  <compiler angle="radian"/>
  <asset>
    <material name="clear" rgba="1 1 1 0"/>
    <material name="solid" rgba="1 1 1 1"/>
    <hfield name="bumps" nrow="5" ncol="5" size="1 1 0.3 0.1"/>
    <mesh name="tetra" vertex="0 0 0  0.6 0 0  0 0.6 0  0 0 0.6"/>
  </asset>
  <worldbody>
    <geom name="floor" type="plane" size="6 6 0.1" pos="0 0 -0.3"/>
    <geom name="plane_car_group" type="plane" size="0.5 0.5 0.1" pos="-4 -4 0.2" group="1"/>
    <geom name="bumps" type="hfield" hfield="bumps" pos="-3 3 0"/>
    <geom name="tetra" type="mesh" mesh="tetra" pos="3 3 0" euler="0.3 0.2 0.1"/>
    <geom name="box_turned" type="box" size="0.4 0.1 0.3" pos="1 0 0.2" euler="0.2 0.4 0.9"/>
    <geom name="twin_a" type="box" size="0.2 0.2 0.2" pos="-1 0 0.2"/>
    <geom name="twin_b" type="box" size="0.2 0.2 0.2" pos="-1 0 0.2"/>
    <geom name="touching" type="box" size="0.2 0.2 0.2" pos="-1 0.4 0.2"/>
    <geom name="sphere" type="sphere" size="0.3" pos="0 2 0.3"/>
    <geom name="capsule" type="capsule" size="0.1 0.4" pos="2 -2 0.3" euler="1.2 0.3 0"/>
    <geom name="cylinder" type="cylinder" size="0.25 0.2" pos="-2 -2 0.2" euler="0 0.5 0"/>
    <geom name="ellipsoid" type="ellipsoid" size="0.5 0.2 0.3" pos="0 -3 0.3" euler="0.4 0 0.7"/>
    <geom name="car_group" type="box" size="0.3 0.3 0.3" pos="3 0 0.3" group="1"/>
    <geom name="group5" type="box" size="0.3 0.3 0.3" pos="4 -1 0.3" group="5"/>
    <geom name="alpha0" type="box" size="0.3 0.3 0.3" pos="4 1 0.3" rgba="1 0 0 0"/>
    <geom name="clear_material" type="box" size="0.3 0.3 0.3" pos="-4 0 0.3" material="clear"/>
    <geom name="solid_material_alpha0" type="box" size="0.3 0.3 0.3" pos="-4 1.5 0.3" material="solid" rgba="1 0 0 0"/>
    <geom name="tiny" type="sphere" size="0.001" pos="0.5 0.5 0.1"/>
    <!-- far away: the grid's cells grow to keep their number bounded -->
    <geom name="far_marker" type="sphere" size="0.3" pos="300 300 0.3"/>
    <body name="static_child" pos="1 3 0">
      <geom name="static_child_box" type="box" size="0.3 0.1 0.3" euler="0 0 0.6"/>
    </body>
    <body name="excluded" pos="-2 1 0.2">
      <geom name="excluded_box" type="box" size="0.3 0.3 0.3"/>
      <body name="excluded_child" pos="0 1 0">
        <geom name="excluded_child_box" type="box" size="0.2 0.2 0.2"/>
      </body>
    </body>
    <body name="pushable" pos="2 1.5 0.3">
      <freejoint/>
      <geom name="pushable_box" type="box" size="0.2 0.2 0.2"/>
    </body>
    <body name="mocap" mocap="true" pos="-3 -1 0.3">
      <geom name="mocap_sphere" type="sphere" size="0.3"/>
    </body>
  </worldbody>
</mujoco>)";

// The rules model with bumps in its height field (MuJoCo 2.2.2 has no elevation attribute).
ModelPtr rulesModel() {
  ModelPtr model = loadModelFromString(kRulesMjcf, "ray_rules.xml", "ray_rules");
  for (int i = 0; i < 25; ++i) model->hfield_data[i] = static_cast<float>((i * 7) % 5) / 4.0f;
  return model;
}

TEST_F(LidarRayCasterTest, SortsGeomsAsMjRayTreatsThem) {
  ModelPtr model = rulesModel();
  const mjModel* m = model.get();
  const RayCaster caster(m, kLidarGroups.data(), mj_name2id(m, mjOBJ_BODY, "excluded"));
  std::set<std::string> always;
  for (int g : caster.alwaysTested()) always.insert(mj_id2name(m, mjOBJ_GEOM, g));
  // Planes and height fields whatever their group, meshes, moving and mocap bodies.
  const std::set<std::string> expected = {"floor", "plane_car_group", "bumps", "tetra", "pushable_box", "mocap_sphere"};
  EXPECT_EQ(always, expected);
  // In the grid: the 14 static primitives not eliminated (not the car group's, group 5 is
  // enabled, no invisible geom, a material's alpha overrides rgba's; the excluded body's own geom
  // is out, its child's is in: it is welded to the world).
  EXPECT_EQ(caster.gridGeomCount(), 14);
}

TEST_F(LidarRayCasterTest, MatchesMjRayOnTheRulesModel) {
  ModelPtr model = rulesModel();
  const mjModel* m = model.get();
  DataPtr data(mj_makeData(m));
  mjData* d = data.get();
  mj_forward(m, d);
  Comparison cmp(m, mj_name2id(m, mjOBJ_BODY, "excluded"));
  // The moving bodies leave the places they had when the caster was built.
  d->qpos[m->jnt_qposadr[0] + 0] = -1.5;
  d->qpos[m->jnt_qposadr[0] + 1] = -3.5;
  d->mocap_pos[0] = 2.5;
  d->mocap_pos[1] = 2.0;
  mj_forward(m, d);
  core::RandomStream rng(1, "ray rules");
  const Box3 box{{-6, -6, -0.5}, {6, 6, 1.5}};
  for (int i = 0; i < 20000; ++i) {
    double p[3], v[3];
    randomPoint(rng, box, p);
    randomDirection(rng, v);
    cmp.ray(d, p, v);
  }
  // Aimed at every geom from all around (through the ones the ray must not see).
  for (int g = 0; g < m->ngeom; ++g) {
    for (int i = 0; i < 200; ++i) {
      const double* c = d->geom_xpos + 3 * g;
      double p[3], v[3];
      randomDirection(rng, v);
      const double r = rng.uniform(0.5, 4.0), jitter = rng.uniform(0.0, 0.3);
      for (int k = 0; k < 3; ++k) p[k] = c[k] - r * v[k];
      for (int k = 0; k < 3; ++k) v[k] += rng.uniform(-jitter, jitter) / r;
      if (v[0] == 0.0 && v[1] == 0.0 && v[2] == 0.0) continue;
      cmp.ray(d, p, v);
    }
  }
  cmp.expectAllEqual("rules model", 0.3);
}

// Every shipped world (worlds/*.xml, the map_server map) and generated ones.
std::vector<std::string> testWorlds() {
  std::vector<std::string> worlds;
  for (const auto& e : fs::directory_iterator(fs::path(CARBENCH_TEST_DATA_DIR) / "worlds")) {
    if (e.path().extension() == ".xml" || e.path().extension() == ".yaml") worlds.push_back(e.path().string());
  }
  std::sort(worlds.begin(), worlds.end());
  for (const char* w : {"corridor:1", "corridor:7", "clutter:1", "clutter:2", "clutter:3", "barn:0", "barn:57",
                        "barn:123", "barn:199"}) {
    worlds.emplace_back(w);
  }
  return worlds;
}

// Puts the car at (x, y, yaw) with roll and pitch (a tilted lidar) and updates the kinematics.
void placeCar(Simulator& s, double x, double y, double yaw, double roll, double pitch) {
  const mjModel* m = s.model();
  mjData* d = s.mutableData();
  const int adr = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "root")];
  double* q = d->qpos + adr;
  q[0] = x;
  q[1] = y;
  // 10 cm up, so that a tilted car does not sink its wheels into the floor: on the rough world's
  // height field that gives MuJoCo more contacts than its constraint buffer holds.
  q[2] = 0.1;
  const double cr = std::cos(roll / 2), sr = std::sin(roll / 2), cp = std::cos(pitch / 2), sp = std::sin(pitch / 2),
               cy = std::cos(yaw / 2), sy = std::sin(yaw / 2);
  q[3] = cr * cp * cy + sr * sp * sy;
  q[4] = sr * cp * cy - cr * sp * sy;
  q[5] = cr * sp * cy + sr * cp * sy;
  q[6] = cr * cp * sy - sr * sp * cy;
  mj_forward(m, d);
}

// The lidar's beams as LidarSensor casts them from its site, compared in double.
void compareBeams(Comparison& cmp, const Simulator& s, const LidarParams& lidar) {
  const int site = mj_name2id(s.model(), mjOBJ_SITE, "lidar");
  const double* o = s.data()->site_xpos + 3 * site;
  const double* R = s.data()->site_xmat + 9 * site;
  for (int i = 0; i < lidar.beams; ++i) {
    const double a = -core::kPi + i * lidar.fov_rad / lidar.beams, c = std::cos(a), sn = std::sin(a);
    const double dir[3] = {R[0] * c + R[1] * sn, R[3] * c + R[4] * sn, R[6] * c + R[7] * sn};
    cmp.ray(s.data(), o, dir);
  }
}

// Ranges bit for bit (NaN and infinities included).
bool sameScan(const core::LaserScan& a, const core::LaserScan& b) {
  if (a.ranges.size() != b.ranges.size()) return false;
  for (std::size_t i = 0; i < a.ranges.size(); ++i) {
    if (std::bit_cast<std::uint32_t>(a.ranges[i]) != std::bit_cast<std::uint32_t>(b.ranges[i])) return false;
  }
  return true;
}

TEST_F(LidarRayCasterTest, MatchesMjRayInEveryWorldAtManyPoses) {
  for (const std::string& world : testWorlds()) {
    SCOPED_TRACE(world);
    SimParams p = testing::quietParams(world);
    Simulator s(p, 5);
    const mjModel* m = s.model();
    Comparison cmp(m, mj_name2id(m, mjOBJ_BODY, "base_link"));
    LidarSensor culled(p.lidar, m, 9), plain(p.lidar, m, 9, RayCulling::kNone);
    const Box3 box = worldBox(m, s.data());
    // Seeded by the world's name, not its path: the poses must not depend on where the checkout is.
    core::RandomStream rng(3, fs::path(world).filename().string());
    int same_scans = 0;
    const int poses = 40;
    for (int i = 0; i < poses; ++i) {
      // Level for the first half, then tilted by up to 0.35 rad (rough terrain, a bump).
      const double tilt = i < poses / 2 ? 0.0 : 0.35;
      placeCar(s, rng.uniform(box.lo[0], box.hi[0]), rng.uniform(box.lo[1], box.hi[1]), rng.uniform(-core::kPi, core::kPi),
               rng.uniform(-tilt, tilt), rng.uniform(-tilt, tilt));
      compareBeams(cmp, s, p.lidar);
      same_scans += sameScan(culled.scanNow(m, s.data(), 0.0), plain.scanNow(m, s.data(), 0.0));
      for (int k = 0; k < 100; ++k) {
        double pnt[3], vec[3];
        randomPoint(rng, box, pnt);
        randomDirection(rng, vec);
        cmp.ray(s.data(), pnt, vec);
      }
    }
    EXPECT_EQ(same_scans, poses) << "LidarSensor scans with and without the grid differ";
    cmp.expectAllEqual(world, 0.2);
    bool walls = false;
    for (int g = 0; g < m->ngeom; ++g) walls = walls || isObstacleGeom(m, g, MovingGeoms::kExclude);
    if (walls) {
      EXPECT_GT(cmp.caster().gridGeomCount(), 0) << "the walls are in the grid";
    }
  }
}

}  // namespace
}  // namespace carbench::sim
