// Overlay geoms, trails and cameras: pure functions, no OpenGL needed.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/angles.h"
#include "render/follow_camera.h"
#include "render/overlays.h"
#include "render/scene_renderer.h"

namespace carbench::render {
namespace {

struct TestScene {
  std::vector<mjvGeom> geoms;
  mjvScene scene{};
  explicit TestScene(int max) : geoms(static_cast<std::size_t>(max)) {
    scene.geoms = geoms.data();
    scene.maxgeom = max;
    scene.ngeom = 0;
  }
};

TEST(Overlays, PolylineAddsOneLinePerSegmentAndStopsWhenFull) {
  TestScene t(5);
  std::vector<Point3> pts;
  for (int i = 0; i < 10; ++i) pts.push_back({0.1 * i, 0.0, 0.01});
  EXPECT_EQ(addPolyline(t.scene, pts, 2.0f, {1, 0, 0, 1}), 5);  // 9 segments, room for 5
  EXPECT_EQ(t.scene.ngeom, 5);
  EXPECT_EQ(addSphere(t.scene, {0, 0, 0}, 0.1, {1, 1, 1, 1}), 0);
  const mjvGeom& g = t.geoms[0];
  EXPECT_EQ(g.type, mjGEOM_LINE);
  EXPECT_EQ(g.category, mjCAT_DECOR);
  EXPECT_NEAR(g.size[2], 0.1, 1e-6);  // the connector's length
  EXPECT_FLOAT_EQ(g.rgba[0], 1.0f);
}

TEST(Overlays, RaysMarkersAndSphere) {
  TestScene t(100);
  const std::vector<Point3> ends{{1, 0, 0.1}, {0, 1, 0.1}, {0, 0, 0.1}};  // the last has zero length
  EXPECT_EQ(addRays(t.scene, {0, 0, 0.1}, ends, 1.0f, {1, 0, 0, 1}), 2);
  EXPECT_EQ(addMarkers(t.scene, ends, 0.02, {1, 0, 0, 1}), 3);
  EXPECT_EQ(addSphere(t.scene, {1, 2, 3}, 0.05, {1, 0, 1, 1}), 1);
  const mjvGeom& s = t.geoms[static_cast<std::size_t>(t.scene.ngeom - 1)];
  EXPECT_EQ(s.type, mjGEOM_SPHERE);
  EXPECT_FLOAT_EQ(s.pos[1], 2.0f);
}

TEST(Overlays, TrailKeepsPointsByDistanceAndEndsAtTheCar) {
  Trail trail(0.1);
  for (int i = 0; i <= 100; ++i) trail.add(0.005 * i, 0.0, 0.0);  // 0.5 m in 5 mm steps
  EXPECT_GE(trail.points().size(), 5u);  // about one point per 0.1 m (rounding decides the last)
  EXPECT_LE(trail.points().size(), 6u);
  const auto with_head = trail.withHead();
  EXPECT_NEAR(with_head.back().x, 0.5, 1e-12);
}

TEST(Cameras, FollowCameraLooksAlongTheHeadingAndSmooths) {
  RenderOptions o;
  FollowState s;
  FreeCamera c = followCamera(s, {1.0, 2.0, 0.5}, 1.0 / 30, o);
  EXPECT_NEAR(c.azimuth_deg, 0.5 * 180 / core::kPi, 1e-9);
  EXPECT_NEAR(c.lookat[0], 1.0 + 0.3 * std::cos(0.5), 1e-9);
  EXPECT_DOUBLE_EQ(c.distance, o.follow_distance_m);
  // A sudden jump of the car: the camera follows part of the way in one frame, all of it in 5 s.
  c = followCamera(s, {2.0, 2.0, 0.5}, 1.0 / 30, o);
  EXPECT_GT(s.x, 1.0);
  EXPECT_LT(s.x, 1.2);
  for (int i = 0; i < 150; ++i) followCamera(s, {2.0, 2.0, 0.5}, 1.0 / 30, o);
  EXPECT_NEAR(s.x, 2.0, 1e-3);
  // Heading smoothing goes the short way round +-pi.
  FollowState w{true, 0, 0, 3.1};
  followCamera(w, {0, 0, -3.1}, 1.0 / 30, o);
  EXPECT_GT(std::abs(w.yaw), 3.1);
}

TEST(Cameras, TopCameraSeesTheWholeWorld) {
  const WorldBounds b{-3, 9, -5, 5};
  const FreeCamera c = topCamera(b, 16.0 / 9.0);
  EXPECT_DOUBLE_EQ(c.elevation_deg, -90.0);
  EXPECT_DOUBLE_EQ(c.lookat[0], 3.0);
  EXPECT_DOUBLE_EQ(c.lookat[1], 0.0);
  const double half_h = c.distance * std::tan(0.5 * c.fovy_deg * core::kPi / 180);
  EXPECT_GE(half_h, 5.0);                // the height fits
  EXPECT_GE(half_h * 16.0 / 9.0, 6.0);  // and the width
}

}  // namespace
}  // namespace carbench::render
