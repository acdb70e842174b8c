// The ground-truth occupancy map of a world: box_room's walls are where its file says, the
// inside is free, and the car never appears in the map.
#include "sim/world_map.h"

#include <gtest/gtest.h>

#include "fixture.h"

namespace carbench::sim {
namespace {

class WorldMapTest : public testing::MujocoTest {};

int occupiedCells(const core::OccupancyGrid& g) {
  int n = 0;
  for (auto v : g.data) n += v == core::OccupancyGrid::kOccupied;
  return n;
}

TEST_F(WorldMapTest, BoxRoomWallsAndFreeInterior) {
  Simulator sim(testing::quietParams("box_room"), 1);
  const core::OccupancyGrid g = worldOccupancyGrid(sim.model(), {.resolution_m = 0.05});
  auto cellAt = [&](double x, double y) {
    int cx, cy;
    g.worldToCell(x, y, &cx, &cy);
    EXPECT_TRUE(g.inside(cx, cy)) << x << ", " << y;
    return g.at(cx, cy);
  };
  // Inside of each wall (inner faces x = -2, 3; y = -1.5, 2.5; 0.1 m thick).
  EXPECT_EQ(cellAt(-2.05, 0.5), core::OccupancyGrid::kOccupied);
  EXPECT_EQ(cellAt(3.05, 0.0), core::OccupancyGrid::kOccupied);
  EXPECT_EQ(cellAt(0.0, -1.55), core::OccupancyGrid::kOccupied);
  EXPECT_EQ(cellAt(1.0, 2.55), core::OccupancyGrid::kOccupied);
  // The room's interior (where the car stands, too) and the margin outside are free.
  EXPECT_EQ(cellAt(0.0, 0.0), core::OccupancyGrid::kFree);
  EXPECT_EQ(cellAt(-1.9, -1.4), core::OccupancyGrid::kFree);
  EXPECT_EQ(cellAt(2.9, 2.4), core::OccupancyGrid::kFree);
  EXPECT_EQ(cellAt(-2.3, 0.5), core::OccupancyGrid::kFree);
  // Area: the four walls' footprint (perimeter 2 * (5.2 + 4.0) m... x 0.1 m) in 0.05 m cells.
  const double wall_area = 2 * 4.2 * 0.1 + 2 * 5.0 * 0.1;
  EXPECT_NEAR(occupiedCells(g) * 0.05 * 0.05, wall_area, 0.15 * wall_area);
  // Bounds: walls plus the default 0.5 m margin.
  EXPECT_LE(g.origin.x, -2.1 - 0.5 + 1e-9);
  EXPECT_LE(g.origin.y, -1.6 - 0.5 + 1e-9);
}

TEST_F(WorldMapTest, OpenFloorIsAllFree) {
  Simulator sim(testing::quietParams("flat"), 1);
  const core::OccupancyGrid g = worldOccupancyGrid(sim.model());
  EXPECT_GT(g.width, 0);
  EXPECT_EQ(occupiedCells(g), 0);
}

TEST_F(WorldMapTest, HeightBandExcludesLowGeoms) {
  Simulator sim(testing::quietParams("box_room"), 1);
  // Walls are 0.5 m tall: a band above them sees nothing.
  const core::OccupancyGrid g = worldOccupancyGrid(sim.model(), {.z_min_m = 0.6, .z_max_m = 1.0});
  EXPECT_EQ(occupiedCells(g), 0);
}

}  // namespace
}  // namespace carbench::sim
