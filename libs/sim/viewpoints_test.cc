#include "libs/sim/viewpoints.h"

#include <cmath>

#include <gtest/gtest.h>

#include "libs/sim/builtin_worlds.h"

namespace signmap::sim {
namespace {

// The viewpoint in front of every hotel5 plate puts that plate, fully visible,
// near the image centre, at the requested stand-off.
TEST(ViewpointsTest, EveryHotel5PlateIsCentredAndVisible) {
  auto world = BuiltinWorld("hotel5");
  ASSERT_TRUE(world.ok()) << world.status();
  CameraOptions options;
  options.difficulty = Difficulty::kClean;
  auto camera = CameraRenderer::Create(*world, options);
  ASSERT_TRUE(camera.ok()) << camera.status();
  for (const Door& door : world->doors) {
    CameraMount mount;
    auto view = ViewpointForPlate(*world, door.id, mount, 1.0);
    ASSERT_TRUE(view.ok()) << view.status();
    EXPECT_TRUE(IsFree(*world, {view->T_map_base.x_m, view->T_map_base.y_m})) << door.id;
    mount.pan_rad = view->pan_rad;
    mount.tilt_rad = view->tilt_rad;
    const RenderedView frame = (*camera)->Render(view->T_map_base, mount, 0);
    const VisibleText* plate = nullptr;
    for (const VisibleText& t : frame.texts) {
      if (t.source == VisibleText::Source::kPlate && world->doors[t.index].id == door.id) plate = &t;
    }
    ASSERT_NE(plate, nullptr) << door.id;
    ASSERT_EQ(plate->corners_px.size(), 4u);
    cv::Point2f c(0, 0);
    for (const cv::Point2f& p : plate->corners_px) c += p * 0.25f;
    EXPECT_NEAR(c.x, options.intrinsics.cx, 3.0) << door.id;
    EXPECT_NEAR(c.y, options.intrinsics.cy, 3.0) << door.id;
    EXPECT_GT(plate->visible_fraction, 0.95) << door.id;
    // hotel5's corridor is 1.85 m wide: half-way (0.925 m) is nearer than 1 m.
    EXPECT_NEAR(plate->distance_m, std::hypot(0.925, 1.55 - mount.height_m), 0.05) << door.id;
  }
}

TEST(ViewpointsTest, UnknownDoorIsNotFound) {
  auto world = BuiltinWorld("hotel5");
  ASSERT_TRUE(world.ok());
  auto view = ViewpointForPlate(*world, "d999", CameraMount{});
  EXPECT_EQ(view.status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace signmap::sim
