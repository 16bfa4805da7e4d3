#include "libs/semantic_map/validation.h"

#include <cmath>
#include <cstring>
#include <functional>

#include "gtest/gtest.h"

namespace signmap::semantic_map {
namespace {

TEST(ValidationTest, MapIds) {
  EXPECT_TRUE(ValidateMapId("hotel-5f").ok());
  EXPECT_FALSE(ValidateMapId("").ok());
  EXPECT_FALSE(ValidateMapId("5f").ok());
  EXPECT_FALSE(ValidateMapId("Hotel").ok());
  EXPECT_FALSE(ValidateMapId("hotel-").ok());
  EXPECT_FALSE(ValidateMapId(std::string(64, 'a')).ok());
  EXPECT_EQ(ValidateMapId("a/b").message(), "map_id: only a-z, 0-9 and '-' are allowed");
}

TEST(ValidationTest, ObservationsAreCanonicalised) {
  std::vector<TextObservation> batch(1);
  batch[0].text = "512";
  batch[0].normal = {0, 0, 3};
  batch[0].camera_pose.orientation = Eigen::Quaterniond(2, 0, 0, 0);
  ASSERT_TRUE(ValidateTextObservations(&batch, 10).ok());
  EXPECT_DOUBLE_EQ(batch[0].normal.z(), 1.0);
  EXPECT_DOUBLE_EQ(batch[0].camera_pose.orientation.w(), 1.0);
  batch[0].camera_pose.orientation = Eigen::Quaterniond(0, 0, 0, 0);
  EXPECT_EQ(ValidateTextObservations(&batch, 10).message(),
            "observations[0].camera_pose.orientation: zero quaternion");
  batch[0].camera_pose.orientation = Eigen::Quaterniond::Identity();
  batch[0].normal.y() = INFINITY;
  EXPECT_EQ(ValidateTextObservations(&batch, 10).message(), "observations[0].normal.y: not finite");
  std::vector<TextObservation> empty;
  EXPECT_EQ(ValidateTextObservations(&empty, 10).message(), "observations: empty batch");
}

TEST(ValidationTest, KeyframesAndGrids) {
  std::vector<Keyframe> keyframes(2);
  keyframes[0].id = 1;
  keyframes[1].id = 1;
  EXPECT_EQ(ValidateKeyframes(&keyframes, 10).message(), "keyframes[1].id: duplicate id 1");
  keyframes[1].id = 2;
  keyframes[1].bow_vector = {{5, 0.1}, {2, 0.3}};
  ASSERT_TRUE(ValidateKeyframes(&keyframes, 10).ok());
  EXPECT_EQ(keyframes[1].bow_vector[0].first, 2u);
  OccupancyGrid grid;
  grid.width = 2;
  grid.height = 2;
  grid.cells = {0, 100, -1};
  EXPECT_EQ(ValidateOccupancyGrid(grid, 100).message(),
            "grid.cells: has 3 cells, width × height = 4");
  grid.cells = {0, 100, -1, 101};
  EXPECT_EQ(ValidateOccupancyGrid(grid, 100).message(), "grid.cells[3]: must be -1 or in [0, 100]");
  grid.cells[3] = 0;
  EXPECT_TRUE(ValidateOccupancyGrid(grid, 100).ok());
  EXPECT_FALSE(ValidateOccupancyGrid(grid, 3).ok());
}

TEST(ValidationTest, KeyframeFeatures) {
  std::vector<Keyframe> keyframes(1);
  keyframes[0].id = 3;
  keyframes[0].features.resize(2);
  for (KeyframeFeature& f : keyframes[0].features) f.descriptor.assign(32, '\x01');
  ASSERT_TRUE(ValidateKeyframes(&keyframes, 10).ok());
  const auto expect = [&](const std::function<void(KeyframeFeature*)>& spoil,
                          const std::string& message) {
    std::vector<Keyframe> bad = keyframes;
    spoil(&bad[0].features[1]);
    const absl::Status s = ValidateKeyframes(&bad, 10);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_EQ(s.message(), message);
  };
  expect([](KeyframeFeature* f) { f->descriptor.resize(31); },
         "keyframes[0].features[1].feature_descriptor: 31 bytes; must be 32 (a 256-bit binary "
         "descriptor)");
  expect([](KeyframeFeature* f) { f->descriptor.clear(); },
         "keyframes[0].features[1].feature_descriptor: 0 bytes; must be 32 (a 256-bit binary "
         "descriptor)");
  expect([](KeyframeFeature* f) { f->x_px = std::nanf(""); },
         "keyframes[0].features[1].x_px: must be finite, in [-1e6, 1e6]");
  expect([](KeyframeFeature* f) { f->y_px = INFINITY; },
         "keyframes[0].features[1].y_px: must be finite, in [-1e6, 1e6]");
  expect([](KeyframeFeature* f) { f->octave = 32; },
         "keyframes[0].features[1].octave: must be in [0, 31], got 32");
  expect([](KeyframeFeature* f) { f->size_px = -1; },
         "keyframes[0].features[1].size_px: must be finite and >= 0");
  expect([](KeyframeFeature* f) { f->angle_deg = 360; },
         "keyframes[0].features[1].angle_deg: must be in [0, 360) or -1");
  expect([](KeyframeFeature* f) { f->map_point_id = -5; },
         "keyframes[0].features[1].map_point_id: must be >= 0 (0 = none)");
  std::vector<Keyframe> many = keyframes;
  many[0].features.resize(kMaxKeyframeFeatures + 1, keyframes[0].features[0]);
  EXPECT_EQ(ValidateKeyframes(&many, 10).message(),
            "keyframes[0].features: 10001 items exceed the limit of 10000");
}

TEST(ValidationTest, KeyframeFeaturesPackRoundTrip) {
  std::vector<KeyframeFeature> features(3);
  for (size_t i = 0; i < features.size(); ++i) {
    features[i].x_px = -1.25f * i;
    features[i].y_px = 1e5f + i;
    features[i].octave = static_cast<int32_t>(i);
    features[i].size_px = 31.5f;
    features[i].angle_deg = i == 0 ? -1.0f : 359.5f;
    features[i].map_point_id = i == 1 ? 0 : (int64_t{1} << 50) + i;
    for (int b = 0; b < 32; ++b) features[i].descriptor.push_back(static_cast<char>(255 - b - i));
  }
  const std::string packed = PackKeyframeFeatures(features);
  ASSERT_EQ(packed.size(), 3 * kKeyframeFeatureBytes);
  // The documented layout: x_px little-endian at offset 0 of record 1.
  float x1;
  std::memcpy(&x1, packed.data() + kKeyframeFeatureBytes, 4);
  EXPECT_EQ(x1, -1.25f);
  EXPECT_EQ(static_cast<uint8_t>(packed[kKeyframeFeatureBytes + 28]), 254);  // descriptor[0]
  absl::StatusOr<std::vector<KeyframeFeature>> back = UnpackKeyframeFeatures(packed);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, features);
  EXPECT_TRUE(UnpackKeyframeFeatures("")->empty());
  EXPECT_EQ(UnpackKeyframeFeatures(packed.substr(1)).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(ValidationTest, MapPoints) {
  std::vector<MapPoint> points(2);
  points[0].id = 1;
  points[1].id = 2;
  EXPECT_TRUE(ValidateMapPoints(points, 10).ok());
  EXPECT_EQ(ValidateMapPoints(points, 1).message(), "map_points: 2 items exceed the limit of 1");
  EXPECT_EQ(ValidateMapPoints({}, 10).code(), absl::StatusCode::kInvalidArgument);
  points[1].position_m.y() = std::nan("");
  EXPECT_EQ(ValidateMapPoints(points, 10).message(), "map_points[1].position.y_m: not finite");
  points[1].position_m.y() = 0.0;
  points[1].descriptor = std::string(kMapPointDescriptorBytes, '\xff');
  EXPECT_TRUE(ValidateMapPoints(points, 10).ok());
  points[1].descriptor.resize(31);
  EXPECT_EQ(ValidateMapPoints(points, 10).message(),
            "map_points[1].feature_descriptor: 31 bytes; must be empty or 32 (a 256-bit binary "
            "descriptor)");
  points[1].descriptor.clear();
  points[0].id = 2;
  EXPECT_EQ(ValidateMapPoints(points, 10).message(), "map_points[1].map_point_id: duplicate id");
}

}  // namespace
}  // namespace signmap::semantic_map
