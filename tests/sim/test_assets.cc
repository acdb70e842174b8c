#include <filesystem>
#include <fstream>
#include <sstream>

#include "fixture.h"
#include "sim/car_params.h"
#include "sim/world.h"

namespace carbench::sim {
namespace {

namespace fs = std::filesystem;
using testing::MujocoTest;

std::vector<std::string> filesIn(const std::string& sub, const std::string& ext) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(fs::path(CARBENCH_TEST_DATA_DIR) / sub)) {
    if (e.path().extension() == ext) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

class AssetTest : public MujocoTest {};

TEST_F(AssetTest, EveryModelAndWorldLoadsWithoutWarnings) {
  auto files = filesIn("models", ".xml");
  const auto worlds = filesIn("worlds", ".xml");
  files.insert(files.end(), worlds.begin(), worlds.end());
  ASSERT_GE(worlds.size(), 5u);
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    ModelPtr m = loadModelFile(f);
    ASSERT_NE(m, nullptr);
    DataPtr d(mj_makeData(m.get()));
    mj_forward(m.get(), d.get());
    for (int i = 0; i < 100; ++i) mj_step(m.get(), d.get());
    for (const auto& w : dataWarnings(d.get())) ADD_FAILURE() << w;
  }
}

TEST_F(AssetTest, EveryWorldComposesWithTheCarAndRuns) {
  for (const auto& f : filesIn("worlds", ".xml")) {
    SCOPED_TRACE(f);
    SimParams p;
    p.world.file = f;
    Simulator s(p, 1);
    testing::driveFor(s, 0.2, 0.0, 0.5);
    expectNoDataWarnings(s);
  }
}

TEST_F(AssetTest, ShippedCarIsTheGeneratedDefault) {
  std::ifstream in(fs::path(CARBENCH_TEST_DATA_DIR) / "models" / "diffcar.xml");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), generateCarMjcf(CarParams{}, SensorMounts{}))
      << "models/diffcar.xml is stale: regenerate it with `carbench model --out models/diffcar.xml`";
}

TEST_F(AssetTest, DefaultCarHasTheSmartCarSize) {
  SimParams p = testing::quietParams();
  Simulator s(p, 1);
  const mjModel* m = s.model();
  double mass = 0;
  for (int b = 1; b < m->nbody; ++b) mass += m->body_mass[b];
  EXPECT_NEAR(mass, 2.0, 0.05);
  const int wl = mj_name2id(m, mjOBJ_GEOM, "wheel_left");
  EXPECT_DOUBLE_EQ(m->geom_size[3 * wl], 0.0325);
  const int bl = mj_name2id(m, mjOBJ_BODY, "wheel_left");
  const int br = mj_name2id(m, mjOBJ_BODY, "wheel_right");
  EXPECT_NEAR(m->body_pos[3 * bl + 1] - m->body_pos[3 * br + 1], 0.165, 1e-12);
  EXPECT_EQ(m->geom_condim[wl], 6);
  EXPECT_DOUBLE_EQ(m->geom_friction[3 * wl], 1.2);
  for (const char* site : {"lidar", "imu", "jp61"}) EXPECT_GE(mj_name2id(m, mjOBJ_SITE, site), 0) << site;
}

}  // namespace
}  // namespace carbench::sim

