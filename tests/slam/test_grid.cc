#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/map_io.h"
#include "slam/grid_mapper.h"
#include "slam/synthetic_scans.h"

namespace carbench::slam {
namespace {

TEST(GridMapper, KnownBoxIsOccupiedOnTheWallsAndFreeInside) {
  const std::vector<test::Segment> box = {{-2, -1, 2, -1}, {2, -1, 2, 1}, {2, 1, -2, 1}, {-2, 1, -2, -1}};
  ScanFilterParams f;
  f.voxel_m = 0.0;
  std::vector<MapScan> scans;
  for (const core::Pose2 p : {core::Pose2{0, 0, 0}, core::Pose2{-1, 0.2, 1.0}, core::Pose2{1.2, -0.3, -2.0}}) {
    scans.push_back({p, scanToPoints(test::castScan(box, p, 720), f)});
  }
  GridMapParams gp;
  const core::OccupancyGrid g = GridMapper(gp).build(scans);
  EXPECT_DOUBLE_EQ(g.resolution, 0.05);
  auto value = [&](double x, double y) {
    int cx, cy;
    g.worldToCell(x, y, &cx, &cy);
    return g.inside(cx, cy) ? g.at(cx, cy) : core::OccupancyGrid::kUnknown;
  };
  EXPECT_EQ(value(0.5, 0.5), core::OccupancyGrid::kFree);
  EXPECT_EQ(value(-1.5, -0.5), core::OccupancyGrid::kFree);
  EXPECT_EQ(value(3.0, 0.0), core::OccupancyGrid::kUnknown);  // behind a wall
  // The walls: every wall cell along y = 1 is occupied (the end point lands in that row or the one below).
  int occupied = 0, total = 0;
  for (double x = -1.9; x <= 1.9; x += 0.05) {
    ++total;
    occupied += (value(x, 1.0 - 0.01) == core::OccupancyGrid::kOccupied || value(x, 1.0 + 0.01) == core::OccupancyGrid::kOccupied) ? 1 : 0;
  }
  EXPECT_GE(occupied, total * 9 / 10);
  // map_server round trip and IoU against itself.
  const auto dir = std::filesystem::temp_directory_path() / "carbench_test_grid";
  std::filesystem::create_directories(dir);
  core::writeMapYaml(g, (dir / "box").string());
  const core::OccupancyGrid back = core::readMapYaml((dir / "box.yaml").string());
  EXPECT_EQ(back.width, g.width);
  EXPECT_NEAR(mapIou(back, g), 1.0, 1e-9);
  core::writeGridPng(g, (dir / "box.png").string());
  EXPECT_TRUE(std::filesystem::exists(dir / "box.png"));
}

TEST(GridMapper, MapYamlPointingAtMissingImageIsAnError) {
  const auto dir = std::filesystem::temp_directory_path() / "carbench_test_grid_bad";
  std::filesystem::create_directories(dir);
  {
    std::ofstream y(dir / "bad.yaml");
    y << "image: missing.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  }
  EXPECT_THROW(core::readMapYaml((dir / "bad.yaml").string()), core::ConfigError);
}

}  // namespace
}  // namespace carbench::slam
