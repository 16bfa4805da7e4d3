// Schema-migration test cases shared by the SQLite and PostgreSQL test
// binaries: the rows a version-4 database holds before it is migrated, and
// what a migrated store must answer for them. Each binary turns a current
// database back into the version-4 layout its own way (SQL dialects differ).
#pragma once

#include <cstdint>

#include "gtest/gtest.h"
#include "libs/semantic_map/map_store.h"

namespace signmap::semantic_map::testing {

// Two keyframes of map "office": `laser` (id 1, no features) and `visual`
// (id 2, three features with descriptors, camera "robot-a/camera", no
// intrinsics — version 4 had none). Stamps from `t0`.
struct Version4Keyframes {
  Keyframe laser;
  Keyframe visual;
};

inline Version4Keyframes MakeVersion4Keyframes(absl::Time t0) {
  Version4Keyframes k;
  k.laser.id = 1;
  k.laser.stamp = t0;
  k.laser.pose.position_m = {1.5, -2, 0};
  k.visual.id = 2;
  k.visual.stamp = t0 + absl::Seconds(1);
  k.visual.camera_id = "robot-a/camera";
  k.visual.features.resize(3);
  for (size_t i = 0; i < k.visual.features.size(); ++i) {
    k.visual.features[i].x_px = 10.25f * static_cast<float>(i + 1);
    k.visual.features[i].map_point_id = static_cast<int64_t>(i);
    k.visual.features[i].descriptor.assign(kKeyframeDescriptorBytes, static_cast<char>('a' + i));
  }
  return k;
}

// `store` was opened on a version-4 database holding `k` (added with request
// id {"v4-kf", 9}) and migrated it: every row is kept (features equal), the
// visual keyframes already stored are counted, the old request id still
// replays, and a new keyframe keeps its camera intrinsics.
inline void ExpectVersion4RowsMigrated(MapStore* store, const Version4Keyframes& k,
                                       absl::Time t0) {
  absl::StatusOr<MapInfo> info = store->GetMap("office");
  ASSERT_TRUE(info.ok()) << info.status();
  EXPECT_EQ(info->keyframe_count, 2);
  EXPECT_EQ(info->visual_keyframe_count, 1);  // counted by the migration
  absl::StatusOr<Page<Keyframe>> page = store->ListKeyframes("office", {10, ""});
  ASSERT_TRUE(page.ok()) << page.status();
  ASSERT_EQ(page->items.size(), 2u);
  EXPECT_TRUE(page->items[0].features.empty());
  EXPECT_EQ(page->items[1].features, k.visual.features);
  EXPECT_EQ(page->items[1].camera_id, "robot-a/camera");
  EXPECT_FALSE(page->items[1].camera.known());  // stored before intrinsics were
  absl::StatusOr<BatchWriteResult> replay =
      store->AddKeyframes("office", {"v4-kf", 9}, {k.laser, k.visual}, t0);
  ASSERT_TRUE(replay.ok()) << replay.status();
  EXPECT_TRUE(replay->replayed);
  Keyframe with_camera = k.visual;
  with_camera.id = 3;
  with_camera.camera = {640, 480, 525.0, 526.5, 319.5, 239.25, {0.1, -0.2, 0.001, 0.002, 0.03}};
  ASSERT_TRUE(store->AddKeyframes("office", {}, {with_camera}, t0).ok());
  page = store->ListKeyframes("office", {10, ""});
  ASSERT_TRUE(page.ok()) << page.status();
  ASSERT_EQ(page->items.size(), 3u);
  EXPECT_EQ(page->items[2].camera, with_camera.camera);
  EXPECT_EQ(store->GetMap("office")->visual_keyframe_count, 2);
}

}  // namespace signmap::semantic_map::testing
