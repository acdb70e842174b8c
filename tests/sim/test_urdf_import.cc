// URDF cars (sim/urdf_import.h): the shipped TurtleBot3-Burger-like model imports (DAE mesh
// converted, Gazebo tags mapped), drives straight and in a circle as the kinematics says, and
// malformed URDFs (missing wheel joint, bad mesh path) fail with errors naming file and element.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "fixture.h"
#include "sim/urdf_import.h"
#include "support/config_error.h"

namespace carbench::sim {
namespace {

namespace fs = std::filesystem;
using testing::MujocoTest;

std::string shippedUrdf() { return (fs::path(CARBENCH_TEST_DATA_DIR) / "models" / "turtlebot3_burger_like.urdf").string(); }

std::string readText(const std::string& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class UrdfTest : public MujocoTest {};

TEST_F(UrdfTest, ShippedModelImports) {
  UrdfImportOptions o;
  o.mesh_dir = (fs::temp_directory_path() / ("carbench_test_urdf_" + std::to_string(getpid()))).string();
  const UrdfCar car = importUrdf(shippedUrdf(), CarParams{}, o);
  EXPECT_EQ(car.name, "turtlebot3_burger_like");
  EXPECT_NEAR(car.wheel_radius_m, 0.033, 1e-12);  // plugin wheelDiameter 0.066
  EXPECT_NEAR(car.track_m, 0.160, 1e-12);         // plugin wheelSeparation, = the joint origins
  EXPECT_NEAR(car.mass_kg, 0.82 + 0.06 + 0.005 + 0.114, 1e-9);
  EXPECT_NEAR(car.tyre_mu, 0.9, 1e-12);  // min(mu1, mu2)
  EXPECT_NEAR(car.tyre_stiffness, 5000.0 / (car.mass_kg / 4), 1e-6);
  EXPECT_NEAR(car.tyre_damping, 60.0 / (car.mass_kg / 4), 1e-9);
  ASSERT_EQ(car.meshes.size(), 1u);  // one DAE, used by visual and collision, converted once
  for (const char* s : {"name=\"base_link\"", "name=\"wheel_left\"", "name=\"wheel_right\"", "name=\"motor_left\"",
                        "name=\"lidar\"", "name=\"imu\"", "name=\"jp61\"", "type=\"mesh\""}) {
    EXPECT_NE(car.mjcf.find(s), std::string::npos) << s;
  }
  // The DAE is in millimetres with Z up: the converted STL spans metres, chassis above the floor.
  ModelPtr m = [&] {
    SimParams p = testing::quietParams();
    p.car.urdf = shippedUrdf();
    return composeModel(p.physics, p.world, p.car, p.mounts(), "test");
  }();
  const int mesh = mj_name2id(m.get(), mjOBJ_MESH, "mesh_0");
  ASSERT_GE(mesh, 0);
  float lo[3] = {1e9f, 1e9f, 1e9f}, hi[3] = {-1e9f, -1e9f, -1e9f};
  for (int v = 0; v < m->mesh_vertnum[mesh]; ++v) {
    for (int k = 0; k < 3; ++k) {
      const float x = m->mesh_vert[3 * (m->mesh_vertadr[mesh] + v) + k];
      lo[k] = std::min(lo[k], x);
      hi[k] = std::max(hi[k], x);
    }
  }
  // MuJoCo centres meshes on their centroid: check the extents, 0.14 m x 0.14 m x 0.14 m.
  EXPECT_NEAR(hi[0] - lo[0], 0.140, 1e-4);
  EXPECT_NEAR(hi[1] - lo[1], 0.140, 1e-4);
  EXPECT_NEAR(hi[2] - lo[2], 0.140, 1e-4);
}

// The imported car drives through carbench's driver with the nominal geometry from the import.
SimParams burgerParams() {
  SimParams p = testing::quietParams();
  p.car.urdf = shippedUrdf();
  p.car.geometry.wheel_radius_m = 0.033;
  p.car.geometry.track_m = 0.160;
  return p;
}

TEST_F(UrdfTest, DrivesStraight) {
  Simulator s(burgerParams(), 1);
  testing::driveFor(s, 0.2, 0.0, 3.0);
  const auto gt = s.truth();
  EXPECT_NEAR(gt.linear_velocity.x(), 0.2, 0.01);
  EXPECT_NEAR(gt.pose.y, 0.0, 0.01);
  EXPECT_NEAR(gt.pose.yaw, 0.0, 0.02);
  // About 0.2 m/s for 3 s less the motor lag (tau 0.08 s) and the command latency.
  EXPECT_NEAR(gt.pose.x, 0.2 * 3.0, 0.06);
  EXPECT_NEAR(gt.position.z(), 0.0, 0.003);  // base_footprint stays on the floor
  expectNoDataWarnings(s);
}

// The lidar pose the stack is told is the model's lidar site, in base_link: for a URDF car the
// URDF's base_scan (x = -0.032 m, not the configured sensors.lidar.mount of +0.03 m), for
// carbench's own car the configured mount its model is built from. One truth for both.
void expectStackLidarIsModelLidar(const Simulator& s) {
  const mjModel* m = s.model();
  const mjData* d = s.data();
  const int site = mj_name2id(m, mjOBJ_SITE, "lidar"), body = mj_name2id(m, mjOBJ_BODY, "base_link");
  ASSERT_GE(site, 0);
  ASSERT_GE(body, 0);
  // The site's position and x axis in base_link, from the world frames MuJoCo computed.
  const mjtNum* rb = d->xmat + 9 * body;
  const mjtNum* rs = d->site_xmat + 9 * site;
  double p[3] = {0, 0, 0}, ax[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      p[i] += rb[3 * k + i] * (d->site_xpos[3 * site + k] - d->xpos[3 * body + k]);
      ax[i] += rb[3 * k + i] * rs[3 * k];
    }
  }
  const core::Pose2 told = s.lidarMount();
  EXPECT_NEAR(told.x, p[0], 1e-6);
  EXPECT_NEAR(told.y, p[1], 1e-6);
  EXPECT_NEAR(told.yaw, std::atan2(ax[1], ax[0]), 1e-6);
}

TEST_F(UrdfTest, StackIsToldTheModelsLidarMount) {
  const Simulator urdf(burgerParams(), 1);
  expectStackLidarIsModelLidar(urdf);
  EXPECT_NEAR(urdf.lidarMount().x, -0.032, 1e-9) << "the URDF's base_scan, not sensors.lidar.mount";
  SimParams own = testing::quietParams();
  own.lidar.mount.x_m = 0.05;
  own.lidar.mount.yaw_rad = 0.1;
  const Simulator generated(own, 1);
  expectStackLidarIsModelLidar(generated);
  EXPECT_EQ(generated.lidarMount().x, 0.05);
}

TEST_F(UrdfTest, DrivesACircleAsTheKinematicsSays) {
  Simulator s(burgerParams(), 1);
  const double v = 0.2, omega = 0.5;
  testing::driveFor(s, v, omega, 2.0);  // settle
  const auto a = s.truth();
  testing::driveFor(s, v, omega, 4.0);
  const auto b = s.truth();
  // Yaw rate and speed as commanded (unicycle kinematics through the driver's nominal geometry).
  const double yaw_rate = core::angleDiff(b.pose.yaw, a.pose.yaw) / 4.0;
  EXPECT_NEAR(yaw_rate, omega, 0.03 * omega);
  EXPECT_NEAR(b.linear_velocity.x(), v, 0.01);
  // The radius of the circle through the two poses (chord / (2 sin(dyaw / 2))) is v / omega.
  const double dyaw = std::abs(core::angleDiff(b.pose.yaw, a.pose.yaw));
  const double radius = std::hypot(b.pose.x - a.pose.x, b.pose.y - a.pose.y) / (2 * std::sin(dyaw / 2));
  std::printf("burger circle: yaw rate %.4f rad/s (commanded %.2f), radius %.4f m (v / omega %.3f)\n", yaw_rate, omega, radius,
              v / omega);
  EXPECT_NEAR(radius, v / omega, 0.03 * v / omega);
  expectNoDataWarnings(s);
}

TEST_F(UrdfTest, MissingWheelJointNamesFileAndJoint) {
  const fs::path dir = fs::temp_directory_path() / ("carbench_test_urdf_bad_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::string text = readText(shippedUrdf());
  const std::string from = "wheel_left_joint\" type", to = "left_motor_joint\" type";
  text.replace(text.find(from), from.size(), to);
  const std::string file = (dir / "no_left.urdf").string();
  std::ofstream(file) << text;
  const std::string e = test_support::errorOf([&] { importUrdf(file, CarParams{}, {}); });
  EXPECT_NE(e.find("no_left.urdf"), std::string::npos) << e;
  EXPECT_NE(e.find("joint \"wheel_left_joint\" (left drive wheel) not found"), std::string::npos) << e;
  EXPECT_NE(e.find("left_motor_joint"), std::string::npos) << e;  // lists what is there
}

TEST_F(UrdfTest, BadMeshPathNamesFileLinkAndMesh) {
  const fs::path dir = fs::temp_directory_path() / ("carbench_test_urdf_bad_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::string text = readText(shippedUrdf());
  const std::string from = "meshes/burger_like_base.dae\" scale=\"1 1 1\"/></geometry>\n    </collision>";
  text.replace(text.find(from), from.size(), "meshes/nothere.dae\" scale=\"1 1 1\"/></geometry>\n    </collision>");
  const std::string file = (dir / "bad_mesh.urdf").string();
  std::ofstream(file) << text;
  const std::string e = test_support::errorOf([&] { importUrdf(file, CarParams{}, {}); });
  EXPECT_NE(e.find("bad_mesh.urdf: link base_link collision 0: mesh filename=\"package://carbench_models/meshes/nothere.dae\" not found"),
            std::string::npos)
      << e;
  const std::string e2 = test_support::errorOf([&] { importUrdf((dir / "absent.urdf").string(), CarParams{}, {}); });
  EXPECT_NE(e2.find("absent.urdf: URDF file not found"), std::string::npos) << e2;
  std::ofstream(dir / "junk.urdf") << "<robot name=\"x\"><link></robot>";
  const std::string e3 = test_support::errorOf([&] { importUrdf((dir / "junk.urdf").string(), CarParams{}, {}); });
  EXPECT_NE(e3.find("junk.urdf: not a valid URDF"), std::string::npos) << e3;
}

}  // namespace
}  // namespace carbench::sim
