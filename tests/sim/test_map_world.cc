// ROS maps as worlds (sim/map_world.h): a small hand-made PGM with known walls becomes merged
// wall boxes at the right places, a scenario world can name the .yaml, the shipped map loads,
// and the ground-truth map of the generated world reproduces the input map.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/map_io.h"
#include "fixture.h"
#include "sim/map_world.h"
#include "sim/world_map.h"
#include "support/config_error.h"

namespace carbench::sim {
namespace {

namespace fs = std::filesystem;
using testing::MujocoTest;

// 10 x 8 cells at 0.1 m, origin (-0.5, -0.4): a one-cell border wall and a 2 x 2 pillar at
// cells x 6..7, y 3..4. Free inside: x -0.4 .. 0.4, y -0.3 .. 0.3.
std::string writeHandMadeMap(const fs::path& dir) {
  fs::create_directories(dir);
  const int w = 10, h = 8;
  std::vector<unsigned char> px(w * h, 254);
  auto occ = [&](int x, int y) { px[static_cast<std::size_t>((h - 1 - y) * w + x)] = 0; };  // row 0 = top
  for (int x = 0; x < w; ++x) occ(x, 0), occ(x, h - 1);
  for (int y = 0; y < h; ++y) occ(0, y), occ(w - 1, y);
  for (int y = 3; y <= 4; ++y) occ(6, y), occ(7, y);
  std::ofstream pgm(dir / "room.pgm", std::ios::binary);
  pgm << "P5\n" << w << " " << h << "\n255\n";
  pgm.write(reinterpret_cast<const char*>(px.data()), static_cast<std::streamsize>(px.size()));
  pgm.close();
  std::ofstream(dir / "room.yaml") << "image: room.pgm\nresolution: 0.1\norigin: [-0.5, -0.4, 0.0]\nnegate: 0\n"
                                      "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
  return (dir / "room.yaml").string();
}

class MapWorldTest : public MujocoTest {};

TEST_F(MapWorldTest, RunsOfCellsMergeIntoBoxes) {
  const std::string yaml = writeHandMadeMap(fs::temp_directory_path() / ("carbench_test_map_world_" + std::to_string(getpid())));
  const core::OccupancyGrid grid = core::readMapYaml(yaml);
  const auto boxes = mergeOccupiedCells(grid);
  // South wall, north wall, west and east walls (rows 1..6, stacked) and the pillar.
  ASSERT_EQ(boxes.size(), 5u);
  int cells = 0;
  for (const auto& b : boxes) cells += (b.x1 - b.x0 + 1) * (b.y1 - b.y0 + 1);
  EXPECT_EQ(cells, 10 + 10 + 6 + 6 + 4);
  const auto pillar = std::find_if(boxes.begin(), boxes.end(), [](const CellBox& b) { return b.x0 == 6; });
  ASSERT_NE(pillar, boxes.end());
  EXPECT_EQ(pillar->x1, 7);
  EXPECT_EQ(pillar->y0, 3);
  EXPECT_EQ(pillar->y1, 4);
  // A 200 x 200 map with a wall on every row stays a handful of boxes.
  core::OccupancyGrid big(200, 200, 0.05, {}, core::OccupancyGrid::kFree);
  for (int y = 0; y < 200; ++y) big.at(0, y) = big.at(199, y) = big.at(100, y) = core::OccupancyGrid::kOccupied;
  EXPECT_EQ(mergeOccupiedCells(big).size(), 3u);
}

TEST_F(MapWorldTest, ScenarioWorldNamesTheYamlAndWallsAreWhereTheMapSays) {
  const std::string yaml = writeHandMadeMap(fs::temp_directory_path() / ("carbench_test_map_world_" + std::to_string(getpid())));
  SimParams p = testing::quietParams(yaml);
  Simulator s(p, 1);
  const mjModel* m = s.model();
  int walls = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    const char* name = mj_id2name(m, mjOBJ_GEOM, g);
    if (name != nullptr && std::string(name).rfind("map_wall_", 0) == 0) ++walls;
  }
  EXPECT_EQ(walls, 5);
  // Rays from above the origin at wall height: east face at x = 0.4, north face at y = 0.3,
  // the pillar's west face at x = 0.1 along y = 0 - 0.05 (cells y 3..4 span -0.1 .. 0.1).
  mjData* d = s.mutableData();
  auto ray = [&](double x, double y, double dx, double dy) {
    const mjtNum pnt[3] = {x, y, 0.25}, vec[3] = {dx, dy, 0};
    const mjtByte groups[6] = {1, 0, 1, 1, 1, 1};  // not the car
    int geom = -1;
    return mj_ray(m, d, pnt, vec, groups, 1, -1, &geom);
  };
  EXPECT_NEAR(ray(-0.3, 0.25, 1, 0), 0.7, 1e-9);   // above the pillar's rows: east wall
  EXPECT_NEAR(ray(0.0, 0.0, 0, 1), 0.3, 1e-9);     // north wall
  EXPECT_NEAR(ray(-0.3, 0.0, 1, 0), 0.4, 1e-9);    // pillar's west face at x = 0.1
  EXPECT_NEAR(ray(0.0, 0.0, -1, 0), 0.4, 1e-9);    // west wall at x = -0.4
  testing::driveFor(s, 0.1, 0.0, 0.5);
  expectNoDataWarnings(s);
}

TEST_F(MapWorldTest, GroundTruthMapOfTheWorldReproducesTheInput) {
  const std::string yaml = writeHandMadeMap(fs::temp_directory_path() / ("carbench_test_map_world_" + std::to_string(getpid())));
  const core::OccupancyGrid in = core::readMapYaml(yaml);
  SimParams p = testing::quietParams(yaml);
  Simulator s(p, 1);
  WorldMapParams wp;
  wp.resolution_m = 0.1;
  const core::OccupancyGrid out = worldOccupancyGrid(s.model(), wp);
  int compared = 0, mismatched = 0;
  for (int y = 0; y < in.height; ++y) {
    for (int x = 0; x < in.width; ++x) {
      double wx, wy;
      in.cellToWorld(x, y, &wx, &wy);
      int cx, cy;
      out.worldToCell(wx, wy, &cx, &cy);
      if (!out.inside(cx, cy)) continue;
      ++compared;
      mismatched += (in.at(x, y) >= 65) != (out.at(cx, cy) >= 65) ? 1 : 0;
    }
  }
  EXPECT_EQ(compared, in.width * in.height);
  EXPECT_EQ(mismatched, 0);
}

TEST_F(MapWorldTest, ShippedMapLoadsAndDrives) {
  SimParams p = testing::quietParams("map_room");
  Simulator s(p, 1);
  EXPECT_NE(std::string(mj_id2name(s.model(), mjOBJ_GEOM, 0)), "");
  testing::driveFor(s, 0.3, 0.0, 1.0);
  EXPECT_NEAR(s.truth().pose.x, 0.2, 0.15);
  expectNoDataWarnings(s);
}

TEST_F(MapWorldTest, BadMapNamesTheFile) {
  const fs::path dir = fs::temp_directory_path() / ("carbench_test_map_world_bad_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "broken.yaml") << "image: nothere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n";
  SimParams p = testing::quietParams((dir / "broken.yaml").string());
  const std::string e = test_support::errorOf([&] { Simulator s(p, 1); });
  EXPECT_NE(e.find("broken.yaml"), std::string::npos) << e;
}

}  // namespace
}  // namespace carbench::sim
