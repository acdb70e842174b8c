// Bad input gives a ConfigError that names the file and the key; nothing crashes.
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "fixture.h"
#include "support/config_error.h"

namespace carbench::sim {
namespace {

using test_support::errorOf;

class BadInputTest : public testing::MujocoTest {
 protected:
  void TearDown() override { takeMujocoWarnings(); }  // broken files may warn; that is the point
};

TEST_F(BadInputTest, MissingWorldNamesItAndListsShippedWorlds) {
  SimParams p;
  p.world.file = "no_such_world";
  const std::string e = errorOf([&] { Simulator s(p, 1); });
  EXPECT_NE(e.find("world.file"), std::string::npos) << e;
  EXPECT_NE(e.find("no_such_world"), std::string::npos) << e;
  EXPECT_NE(e.find("flat"), std::string::npos) << e;
}

TEST_F(BadInputTest, MalformedWorldNamesTheFile) {
  const auto path = std::filesystem::temp_directory_path() / "carbench_bad_world.xml";
  std::ofstream(path) << "<mujoco><worldbody><geom type='plane' size='1 1 0.1'></worldbody>";
  SimParams p;
  p.world.file = path.string();
  const std::string e = errorOf([&] { Simulator s(p, 1); });
  EXPECT_NE(e.find("carbench_bad_world.xml"), std::string::npos) << e;
  std::filesystem::remove(path);
}

TEST_F(BadInputTest, MissingModelFile) {
  const std::string e = errorOf([] { loadModelFile("/nonexistent/car.xml"); });
  EXPECT_NE(e.find("/nonexistent/car.xml"), std::string::npos) << e;
}

TEST_F(BadInputTest, UnknownAndOutOfRangeParameters) {
  const core::Json unknown = core::Json::parse(R"({"car": {"motor": {"tau": 0.1}}})");
  std::string e = errorOf([&] { readSimParams(&unknown, "scenario.json"); });
  EXPECT_NE(e.find("scenario.json"), std::string::npos) << e;
  EXPECT_NE(e.find("car.motor.tau"), std::string::npos) << e;

  const core::Json range = core::Json::parse(R"({"car": {"calibration": {"left_radius_error_m": 0.01}}})");
  e = errorOf([&] { readSimParams(&range, "scenario.json"); });
  EXPECT_NE(e.find("car.calibration.left_radius_error_m"), std::string::npos) << e;
  EXPECT_NE(e.find("[-0.005, 0.005]"), std::string::npos) << e;
}

TEST_F(BadInputTest, SensorFasterThanPhysics) {
  SimParams p = testing::quietParams();
  p.imu.timing.rate_hz = 1000;
  p.physics.timestep_s = 0.002;
  const std::string e = errorOf([&] { Simulator s(p, 1, "scenario.json"); });
  EXPECT_NE(e.find("imu.rate_hz"), std::string::npos) << e;
}

TEST_F(BadInputTest, ContradictoryCarGeometry) {
  SimParams p = testing::quietParams();
  p.car.geometry.caster_radius_m = 0.05;
  const std::string e = errorOf([&] { Simulator s(p, 1, "scenario.json"); });
  EXPECT_NE(e.find("caster_radius_m"), std::string::npos) << e;
}

}  // namespace
}  // namespace carbench::sim
