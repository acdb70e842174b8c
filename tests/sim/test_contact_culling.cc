// The static-geom culler (sim/static_contact_culling.h) is exact: a car driven into walls,
// cylinders and over a height field moves bit for bit as it does with every geom tested, and
// the culler really switches geoms off while it does.
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <gtest/gtest.h>

#include "fixture.h"
#include "sim/world_geoms.h"

namespace carbench::sim {
namespace {

namespace fs = std::filesystem;

struct Drive {
  double v, omega, seconds;
};

// Steps `s` through `drives` (commands at 50 Hz); returns how many steps had an obstacle contact.
int driveThrough(Simulator& s, const std::vector<Drive>& drives) {
  int contact_steps = 0;
  for (const Drive& d : drives) {
    core::PeriodicSchedule cmd(50.0, s.time());
    const core::Nanos end = s.now() + core::toNanos(d.seconds);
    while (s.now() < end) {
      if (cmd.due(s.now())) {
        cmd.advance();
        s.publish({s.time(), d.v, d.omega});
      }
      s.step();
      contact_steps += s.obstacleContacts() > 0 ? 1 : 0;
    }
  }
  return contact_steps;
}

std::vector<double> state(const Simulator& s) {
  const mjModel* m = s.model();
  const mjData* d = s.data();
  std::vector<double> x(d->qpos, d->qpos + m->nq);
  x.insert(x.end(), d->qvel, d->qvel + m->nv);
  x.insert(x.end(), d->sensordata, d->sensordata + m->nsensordata);
  return x;
}

// Runs the same drive with and without culling; the states must be equal at every step's end.
void expectExact(const SimParams& p, const std::vector<Drive>& drives, bool expect_contacts) {
  Simulator culled(p, 3), plain(p, 3);
  plain.disableContactCulling();
  ASSERT_TRUE(culled.contactCuller().active()) << p.world.file;
  ASSERT_FALSE(plain.contactCuller().active());
  int contacts = 0;
  for (const Drive& d : drives) {
    contacts += driveThrough(culled, {d});
    driveThrough(plain, {d});
    ASSERT_EQ(state(culled), state(plain)) << p.world.file << " at t = " << culled.time();
  }
  if (expect_contacts) {
    EXPECT_GT(contacts, 0) << p.world.file << ": the drive never touched an obstacle";
  }
  int statics = 0;
  for (int g = 0; g < culled.model()->ngeom; ++g) {
    statics += isStaticGeom(culled.model(), g) && culled.model()->geom_type[g] != mjGEOM_PLANE ? 1 : 0;
  }
  EXPECT_LT(culled.contactCuller().geomsOn(), statics) << p.world.file << ": nothing was culled";
}

class ContactCulling : public testing::MujocoTest {};

TEST_F(ContactCulling, OfficeWallsHitHeadOnAndScrapedAreExact) {
  SimParams p = testing::quietParams("office");
  // Straight into a wall, pushing against it, backing off, then a turn along it.
  expectExact(p, {{0.8, 0.0, 4.0}, {0.5, 0.0, 1.0}, {-0.4, 0.0, 1.0}, {0.6, 1.5, 3.0}, {0.8, -0.5, 4.0}}, true);
}

TEST_F(ContactCulling, BarnCylindersAreExact) {
  for (int world : {0, 150}) {
    SimParams p = testing::quietParams("barn:" + std::to_string(world));
    expectExact(p, {{1.0, 0.3, 4.0}, {1.0, -0.6, 4.0}, {-0.5, 0.0, 1.0}, {1.2, 0.0, 4.0}}, true);
  }
}

TEST_F(ContactCulling, FourWheelSkidSteerJackalIsExact) {
  // The jackal preset: four wheel bodies on base_link, each within the culler's chain bound.
  core::Json j = {{"car", {{"preset", "jackal"}}}, {"world", {{"file", "barn:150"}}}};
  SimParams p = readSimParams(&j, "test");
  p.lidar.timing.enabled = false;
  expectExact(p, {{1.0, 0.3, 3.0}, {0.8, -0.8, 3.0}, {-0.5, 0.0, 1.0}, {1.2, 0.0, 3.0}}, true);
}

TEST_F(ContactCulling, RoughHeightFieldAndTrackHallAreExact) {
  expectExact(testing::quietParams("rough"), {{0.6, 0.4, 5.0}, {0.6, -0.8, 5.0}}, false);
  expectExact(testing::quietParams("track_hall"), {{1.0, 0.0, 3.5}, {1.0, 1.2, 3.0}, {1.5, 0.0, 6.0}}, true);
}

TEST_F(ContactCulling, UrdfCarIsExact) {
  SimParams p = testing::quietParams("office");
  p.car.urdf = (fs::path(CARBENCH_TEST_DATA_DIR) / "models" / "turtlebot3_burger_like.urdf").string();
  expectExact(p, {{0.2, 0.0, 8.0}, {0.2, 1.0, 3.0}}, false);
}

TEST_F(ContactCulling, StaysOffWhenAnotherBodyCanMove) {
  // A free box beside the car: the bound covers the car only, so nothing may be culled.
  const fs::path dir = fs::temp_directory_path() / ("carbench_culling_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path world = dir / "pushable.xml";
  std::ofstream(world) << R"(<mujoco><worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <geom name="wall" type="box" pos="4 0 0.25" size="0.05 2 0.25"/>
    <body name="crate" pos="1 0 0.1"><freejoint/><geom type="box" size="0.1 0.1 0.1" mass="1"/></body>
  </worldbody></mujoco>)";
  SimParams p = testing::quietParams(world.string());
  Simulator s(p, 1);
  EXPECT_FALSE(s.contactCuller().active());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace carbench::sim
