#include "libs/semantic_map/map_store_conformance.h"

#include "gmock/gmock.h"

namespace signmap::semantic_map::testing {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

void MapStoreConformanceTest::SetUp() {
  dir_ = MakeTempDir();
  ASSERT_FALSE(dir_.empty());
  absl::StatusOr<std::unique_ptr<MapStore>> store = GetParam().make(dir_);
  ASSERT_TRUE(store.ok()) << store.status();
  store_ = std::move(*store);
}

void MapStoreConformanceTest::TearDown() {
  store_.reset();
  RemoveTree(dir_);
}

namespace {

const absl::Time kT0 = absl::FromUnixSeconds(1'700'000'000);

MapInfo Map(const std::string& id) {
  MapInfo m;
  m.map_id = id;
  m.display_name = "Floor " + id;
  return m;
}

TextObservation Obs(const std::string& text, double x) {
  TextObservation o;
  o.text = text;
  o.confidence = 0.75;
  o.position_m = {x, 1.0, 1.5};
  o.normal = {0.0, -1.0, 0.0};
  o.camera_pose.position_m = {x, 0.0, 1.2};
  o.camera_pose.orientation = Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5);
  o.source_keyframe_id = 7;
  o.observe_time = kT0 + absl::Milliseconds(250);
  return o;
}

TEST_P(MapStoreConformanceTest, CreateGetDeleteMap) {
  absl::StatusOr<MapInfo> created = store_->CreateMap(Map("hotel-5f"), kT0);
  ASSERT_TRUE(created.ok()) << created.status();
  EXPECT_EQ(created->create_time, kT0);
  EXPECT_EQ(store_->CreateMap(Map("hotel-5f"), kT0).status().code(),
            absl::StatusCode::kAlreadyExists);
  absl::StatusOr<MapInfo> got = store_->GetMap("hotel-5f");
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->display_name, "Floor hotel-5f");
  EXPECT_EQ(got->update_time, kT0);
  ASSERT_TRUE(store_->DeleteMap("hotel-5f").ok());
  EXPECT_EQ(store_->GetMap("hotel-5f").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(store_->DeleteMap("hotel-5f").code(), absl::StatusCode::kNotFound);
}

TEST_P(MapStoreConformanceTest, ListMapsPaginates) {
  for (const char* id : {"e", "a", "c", "b", "d"})
    ASSERT_TRUE(store_->CreateMap(Map(id), kT0).ok());
  std::vector<std::string> seen;
  PageRequest page{2, ""};
  int pages = 0;
  while (true) {
    absl::StatusOr<Page<MapInfo>> result = store_->ListMaps(page);
    ASSERT_TRUE(result.ok()) << result.status();
    ++pages;
    for (const MapInfo& m : result->items) seen.push_back(m.map_id);
    if (result->next_page_token.empty()) break;
    page.page_token = result->next_page_token;
  }
  EXPECT_EQ(pages, 3);
  EXPECT_THAT(seen, ElementsAre("a", "b", "c", "d", "e"));
  // Exactly one full page: no token (no empty extra page).
  absl::StatusOr<Page<MapInfo>> all = store_->ListMaps({5, ""});
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->items.size(), 5u);
  EXPECT_TRUE(all->next_page_token.empty());
  EXPECT_EQ(store_->ListMaps({2, "garbage!"}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST_P(MapStoreConformanceTest, ObservationsRoundTripWithIds) {
  ASSERT_TRUE(store_->CreateMap(Map("m"), kT0).ok());
  absl::StatusOr<BatchWriteResult> written =
      store_->AddTextObservations("m", {}, {Obs("512", 1.0), Obs("Anna Weber", 2.0)}, nullptr, kT0);
  ASSERT_TRUE(written.ok()) << written.status();
  ASSERT_EQ(written->ids.size(), 2u);
  EXPECT_LT(written->ids[0], written->ids[1]);
  EXPECT_FALSE(written->replayed);
  absl::StatusOr<Page<TextObservation>> page = store_->ListTextObservations("m", {10, ""});
  ASSERT_TRUE(page.ok());
  ASSERT_EQ(page->items.size(), 2u);
  const TextObservation& o = page->items[1];
  const TextObservation expected = Obs("Anna Weber", 2.0);
  EXPECT_EQ(o.id, written->ids[1]);
  EXPECT_EQ(o.text, expected.text);
  EXPECT_EQ(o.confidence, expected.confidence);
  EXPECT_EQ(o.position_m, expected.position_m);
  EXPECT_EQ(o.normal, expected.normal);
  EXPECT_EQ(o.camera_pose.position_m, expected.camera_pose.position_m);
  EXPECT_EQ(o.camera_pose.orientation.coeffs(), expected.camera_pose.orientation.coeffs());
  EXPECT_EQ(o.source_keyframe_id, 7);
  EXPECT_EQ(o.observe_time, expected.observe_time);
  EXPECT_EQ(store_->GetMap("m")->text_observation_count, 2);
}

TEST_P(MapStoreConformanceTest, RequestIdMakesBatchesIdempotent) {
  ASSERT_TRUE(store_->CreateMap(Map("m"), kT0).ok());
  int updates = 0;
  LandmarkUpdateFn update = [&](const std::vector<TextObservation>&, int64_t) {
    ++updates;
    return LandmarkChanges{};
  };
  const BatchKey key{"req-1", 42};
  absl::StatusOr<BatchWriteResult> first =
      store_->AddTextObservations("m", key, {Obs("512", 1.0)}, update, kT0);
  absl::StatusOr<BatchWriteResult> second =
      store_->AddTextObservations("m", key, {Obs("512", 1.0)}, update, kT0);
  ASSERT_TRUE(first.ok() && second.ok());
  EXPECT_TRUE(second->replayed);
  EXPECT_EQ(first->ids, second->ids);
  EXPECT_EQ(updates, 1);
  EXPECT_EQ(store_->GetMap("m")->text_observation_count, 1);
  const absl::Status reused =
      store_->AddTextObservations("m", {"req-1", 43}, {Obs("513", 1.0)}, update, kT0).status();
  EXPECT_EQ(reused.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(reused.message()), HasSubstr("req-1"));
  // Another kind of batch may not reuse the id either.
  Keyframe k;
  k.id = 1;
  EXPECT_EQ(store_->AddKeyframes("m", key, {k}, kT0).status().code(),
            absl::StatusCode::kFailedPrecondition);
}

TEST_P(MapStoreConformanceTest, LandmarkChangesCommitWithTheBatch) {
  ASSERT_TRUE(store_->CreateMap(Map("m"), kT0).ok());
  auto upsert = [](const std::vector<TextObservation>& stored, int64_t) {
    LandmarkChanges changes;
    for (const TextObservation& o : stored) {
      TextLandmark l;
      l.id = o.id;
      l.text = o.text;
      l.kind = LandmarkKind::kRoomNumber;
      l.position_m = o.position_m;
      l.observation_count = 1;
      l.confidence_sum = o.confidence;
      l.first_seen_time = l.last_seen_time = o.observe_time;
      l.observation_ids = {o.id};
      changes.upserts.push_back(l);
    }
    return changes;
  };
  absl::StatusOr<BatchWriteResult> a =
      store_->AddTextObservations("m", {}, {Obs("512", 1.0), Obs("513", 5.0)}, upsert, kT0);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(store_->GetMap("m")->text_landmark_count, 2);
  // Merge the second into the first: upsert one, delete the other.
  const int64_t keep = a->ids[0], drop = a->ids[1];
  LandmarkUpdateFn merge = [&](const std::vector<TextObservation>&, int64_t) {
    LandmarkChanges changes;
    TextLandmark l;
    l.id = keep;
    l.text = "512-513";
    l.observation_count = 3;
    l.observation_ids = {keep, drop, drop + 1};
    changes.upserts.push_back(l);
    changes.deleted_ids = {drop, 999999};
    return changes;
  };
  ASSERT_TRUE(store_->AddTextObservations("m", {}, {Obs("x", 3.0)}, merge, kT0).ok());
  absl::StatusOr<Page<TextLandmark>> page = store_->ListTextLandmarks("m", {10, ""});
  ASSERT_TRUE(page.ok());
  ASSERT_EQ(page->items.size(), 1u);
  EXPECT_EQ(page->items[0].text, "512-513");
  EXPECT_THAT(page->items[0].observation_ids, ElementsAre(keep, drop, drop + 1));
  EXPECT_EQ(store_->GetMap("m")->text_landmark_count, 1);
  EXPECT_EQ(store_->GetMap("m")->text_observation_count, 3);
}

TEST_P(MapStoreConformanceTest, FailedUpdateRollsTheBatchBack) {
  ASSERT_TRUE(store_->CreateMap(Map("m"), kT0).ok());
  LandmarkUpdateFn fail =
      [](const std::vector<TextObservation>&, int64_t) -> absl::StatusOr<LandmarkChanges> {
    return absl::InternalError("boom");
  };
  EXPECT_EQ(
      store_->AddTextObservations("m", {"r", 1}, {Obs("512", 1.0)}, fail, kT0).status().code(),
      absl::StatusCode::kInternal);
  EXPECT_TRUE(store_->ListTextObservations("m", {10, ""})->items.empty());
  EXPECT_EQ(store_->GetMap("m")->text_observation_count, 0);
  // The request id was not consumed.
  EXPECT_FALSE(
      store_->AddTextObservations("m", {"r", 1}, {Obs("512", 1.0)}, nullptr, kT0)->replayed);
}

TEST_P(MapStoreConformanceTest, LandmarkRevisionCountsTextWritesOnly) {
  ASSERT_TRUE(store_->CreateMap(Map("m"), kT0).ok());
  EXPECT_EQ(store_->GetMap("m")->landmark_revision, 0);
  std::vector<int64_t> seen;
  LandmarkUpdateFn record = [&](const std::vector<TextObservation>&, int64_t revision) {
    seen.push_back(revision);
    return LandmarkChanges{};
  };
  ASSERT_TRUE(store_->AddTextObservations("m", {"a", 1}, {Obs("512", 1.0)}, record, kT0).ok());
  ASSERT_TRUE(store_->AddTextObservations("m", {}, {Obs("513", 2.0)}, record, kT0).ok());
  EXPECT_THAT(seen, ElementsAre(0, 1));  // the revision before each write
  EXPECT_EQ(store_->GetMap("m")->landmark_revision, 2);
  // A replay and a rolled-back batch leave it alone, and so do other layers.
  ASSERT_TRUE(store_->AddTextObservations("m", {"a", 1}, {Obs("512", 1.0)}, record, kT0)->replayed);
  LandmarkUpdateFn abort = [](const std::vector<TextObservation>&,
                              int64_t) -> absl::StatusOr<LandmarkChanges> {
    return absl::AbortedError("stale");
  };
  EXPECT_EQ(store_->AddTextObservations("m", {}, {Obs("514", 3.0)}, abort, kT0).status().code(),
            absl::StatusCode::kAborted);
  Keyframe k;
  k.id = 1;
  ASSERT_TRUE(store_->AddKeyframes("m", {}, {k}, kT0).ok());
  EXPECT_EQ(store_->GetMap("m")->landmark_revision, 2);
  // A replacement expecting an older revision is refused and writes nothing.
  TextLandmark l;
  l.id = 1;
  l.text = "512";
  l.observation_ids = {1};
  const absl::Status refused = store_->ReplaceTextLandmarks("m", {l}, kT0, 1);
  EXPECT_EQ(refused.code(), absl::StatusCode::kAborted) << refused;
  EXPECT_EQ(store_->GetMap("m")->text_landmark_count, 0);
  ASSERT_TRUE(store_->ReplaceTextLandmarks("m", {l}, kT0, 2).ok());
  EXPECT_EQ(store_->GetMap("m")->landmark_revision, 3);
  EXPECT_EQ(store_->GetMap("m")->text_landmark_count, 1);
  ASSERT_TRUE(store_->ReplaceTextLandmarks("m", {l}, kT0, -1).ok());  // unconditional
  EXPECT_EQ(store_->GetMap("m")->landmark_revision, 4);
}

TEST_P(MapStoreConformanceTest, UnknownMapIsNotFound) {
  const auto kNotFound = absl::StatusCode::kNotFound;
  EXPECT_EQ(store_->AddTextObservations("nope", {}, {Obs("1", 0)}, nullptr, kT0).status().code(),
            kNotFound);
  EXPECT_EQ(store_->ListTextObservations("nope", {10, ""}).status().code(), kNotFound);
  EXPECT_EQ(store_->ListTextLandmarks("nope", {10, ""}).status().code(), kNotFound);
  EXPECT_EQ(store_->ReplaceTextLandmarks("nope", {}, kT0, -1).code(), kNotFound);
  EXPECT_EQ(store_->AddKeyframes("nope", {}, {Keyframe{}}, kT0).status().code(), kNotFound);
  EXPECT_EQ(store_->ListKeyframes("nope", {10, ""}).status().code(), kNotFound);
  EXPECT_EQ(store_->AddMapPoints("nope", {}, {MapPoint{}}, kT0).status().code(), kNotFound);
  EXPECT_EQ(store_->PutOccupancyGrid("nope", OccupancyGrid{}, kT0).status().code(), kNotFound);
  EXPECT_EQ(store_->GetOccupancyGrid("nope", 0).status().code(), kNotFound);
  EXPECT_EQ(store_->GetTopologicalGraph("nope").status().code(), kNotFound);
  EXPECT_EQ(store_->ReplaceTopologicalGraph("nope", {}, kT0).code(), kNotFound);
}

TEST_P(MapStoreConformanceTest, KeyframesAndMapPoints) {
  ASSERT_TRUE(store_->CreateMap(Map("m"), kT0).ok());
  Keyframe k;
  k.id = 10;
  k.stamp = kT0;
  k.pose.position_m = {1, 2, 0.3};
  k.bow_vector = {{3, 0.5}, {900, 0.25}};
  k.scene_label = "corridor";
  k.scene_activity = 0.9;
  Keyframe k2 = k;
  k2.id = 11;
  ASSERT_TRUE(store_->AddKeyframes("m", {}, {k, k2}, kT0).ok());
  // A batch with a taken id is refused as a whole.
  Keyframe k3 = k;
  k3.id = 12;
  EXPECT_EQ(store_->AddKeyframes("m", {}, {k3, k}, kT0).status().code(),
            absl::StatusCode::kAlreadyExists);
  absl::StatusOr<Page<Keyframe>> page = store_->ListKeyframes("m", {1, ""});
  ASSERT_TRUE(page.ok());
  ASSERT_EQ(page->items.size(), 1u);
  EXPECT_EQ(page->items[0].bow_vector, k.bow_vector);
  EXPECT_EQ(page->items[0].scene_label, "corridor");
  EXPECT_EQ(page->items[0].pose.position_m, k.pose.position_m);
  page = store_->ListKeyframes("m", {1, page->next_page_token});
  ASSERT_TRUE(page.ok());
  EXPECT_EQ(page->items[0].id, 11);
  EXPECT_TRUE(page->next_page_token.empty());
  EXPECT_EQ(store_->GetMap("m")->keyframe_count, 2);

  MapPoint p;
  p.id = 5;
  p.position_m = {1, 2, 3};
  p.keyframe_ids = {10, 11};
  // Every byte value, NUL and 0xff included, survives the round trip.
  for (size_t b = 0; b < kMapPointDescriptorBytes; ++b) p.descriptor.push_back(char(b * 37 + 255));
  MapPoint bare;  // no descriptor
  bare.id = 6;
  bare.position_m = {-1, 0.5, 2};
  ASSERT_TRUE(store_->AddMapPoints("m", {"pts", 9}, {p, bare}, kT0).ok());
  EXPECT_TRUE(store_->AddMapPoints("m", {"pts", 9}, {p, bare}, kT0)->replayed);
  absl::StatusOr<Page<MapPoint>> points = store_->ListMapPoints("m", {10, ""});
  ASSERT_TRUE(points.ok());
  ASSERT_EQ(points->items.size(), 2u);
  EXPECT_THAT(points->items[0].keyframe_ids, ElementsAre(10, 11));
  EXPECT_EQ(points->items[0].position_m, p.position_m);
  EXPECT_EQ(points->items[0].descriptor, p.descriptor);
  EXPECT_EQ(points->items[1].descriptor, "");
  EXPECT_EQ(points->items[1].position_m, bare.position_m);
  EXPECT_EQ(store_->GetMap("m")->map_point_count, 2);
}

// Visual keyframes carry their features (schema version 4): every field,
// every descriptor byte value and a 1,000-feature keyframe survive the
// round trip; laser keyframes (none) stay empty; pages and replays work as
// for other keyframes.
TEST_P(MapStoreConformanceTest, KeyframeFeaturesRoundTripAndPage) {
  ASSERT_TRUE(store_->CreateMap(Map("m"), kT0).ok());
  Keyframe laser;
  laser.id = 1;
  laser.stamp = kT0;
  Keyframe visual;
  visual.id = 2;
  visual.stamp = kT0 + absl::Milliseconds(100);
  visual.pose.position_m = {1, 2, 0.3};
  visual.camera_id = "robot-1/camera";
  visual.camera = {640, 480, 525.125, 524.875, 319.5, 239.5, {-0.25, 0.0625, 1e-3, -2e-4, 0.0}};
  for (int i = 0; i < 1000; ++i) {
    KeyframeFeature f;
    f.x_px = -0.5f + 0.637f * i;
    f.y_px = 479.75f - 0.25f * i;
    f.octave = i % 8;
    f.size_px = 31.0f * (1 + f.octave);
    f.angle_deg = i % 7 == 0 ? -1.0f : 359.99f * (i % 100) / 100;
    f.map_point_id = i % 3 == 0 ? 0 : (int64_t{1} << 40) + i;
    for (size_t b = 0; b < kKeyframeDescriptorBytes; ++b) {
      f.descriptor.push_back(static_cast<char>((b * 37 + i) & 0xff));
    }
    visual.features.push_back(std::move(f));
  }
  Keyframe small = visual;
  small.id = 3;
  small.features.resize(1);
  small.camera_id.clear();
  small.camera.distortion.clear();
  const BatchKey key{"kf-features", 77};
  ASSERT_TRUE(store_->AddKeyframes("m", key, {laser, visual, small}, kT0).ok());
  EXPECT_TRUE(store_->AddKeyframes("m", key, {laser, visual, small}, kT0)->replayed);
  std::vector<Keyframe> listed;
  std::string token;
  int pages = 0;
  do {
    absl::StatusOr<Page<Keyframe>> page = store_->ListKeyframes("m", {1, token});
    ASSERT_TRUE(page.ok()) << page.status();
    ASSERT_EQ(page->items.size(), 1u);
    listed.push_back(page->items[0]);
    token = page->next_page_token;
    ++pages;
  } while (!token.empty() && pages < 10);
  ASSERT_EQ(listed.size(), 3u);
  EXPECT_EQ(listed[0].id, 1);
  EXPECT_TRUE(listed[0].features.empty());
  EXPECT_EQ(listed[0].camera_id, "");
  EXPECT_EQ(listed[1].id, 2);
  EXPECT_EQ(listed[1].camera_id, "robot-1/camera");
  ASSERT_EQ(listed[1].features.size(), visual.features.size());
  for (size_t i = 0; i < visual.features.size(); ++i) {
    ASSERT_EQ(listed[1].features[i], visual.features[i]) << "feature " << i;
  }
  EXPECT_EQ(listed[1].pose.position_m, visual.pose.position_m);
  EXPECT_FALSE(listed[0].camera.known());
  EXPECT_EQ(listed[1].camera, visual.camera);
  ASSERT_EQ(listed[2].features.size(), 1u);
  EXPECT_EQ(listed[2].features[0], visual.features[0]);
  EXPECT_EQ(listed[2].camera, small.camera);
  EXPECT_TRUE(listed[2].camera.distortion.empty());
  EXPECT_EQ(store_->GetMap("m")->keyframe_count, 3);
  EXPECT_EQ(store_->GetMap("m")->visual_keyframe_count, 2);  // the laser one has no features
}

TEST_P(MapStoreConformanceTest, OccupancyGridVersions) {
  ASSERT_TRUE(store_->CreateMap(Map("m"), kT0).ok());
  EXPECT_EQ(store_->GetOccupancyGrid("m", 0).status().code(), absl::StatusCode::kNotFound);
  OccupancyGrid g;
  g.width = 3;
  g.height = 2;
  g.resolution_m = 0.05;
  g.origin = {-1.0, -2.0, 0.1};
  g.cells = {-1, 0, 100, 50, 0, -1};
  absl::StatusOr<OccupancyGrid> v1 = store_->PutOccupancyGrid("m", g, kT0);
  g.cells[0] = 100;
  absl::StatusOr<OccupancyGrid> v2 = store_->PutOccupancyGrid("m", g, kT0 + absl::Seconds(1));
  ASSERT_TRUE(v1.ok() && v2.ok());
  EXPECT_EQ(v1->version, 1);
  EXPECT_EQ(v2->version, 2);
  absl::StatusOr<OccupancyGrid> latest = store_->GetOccupancyGrid("m", 0);
  ASSERT_TRUE(latest.ok());
  EXPECT_EQ(latest->version, 2);
  EXPECT_EQ(latest->cells, g.cells);
  EXPECT_EQ(latest->origin.yaw_rad, 0.1);
  EXPECT_EQ(latest->update_time, kT0 + absl::Seconds(1));
  EXPECT_EQ(store_->GetOccupancyGrid("m", 1)->cells[0], -1);
  EXPECT_EQ(store_->GetOccupancyGrid("m", 3).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(store_->GetMap("m")->occupancy_grid_version, 2);
}

TEST_P(MapStoreConformanceTest, TopologicalGraphIsReplaced) {
  ASSERT_TRUE(store_->CreateMap(Map("m"), kT0).ok());
  absl::StatusOr<TopologicalGraph> empty = store_->GetTopologicalGraph("m");
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(empty->nodes.empty());
  TopologicalGraph g;
  g.build_time = kT0;
  g.nodes = {{1, TopoNodeKind::kCorridorEnd, PlaceType::kCorridorEnd, {0, 0}, {1, 2, 3}, 0, ""},
             {2, TopoNodeKind::kDoor, PlaceType::kDoorArea, {2, 0}, {4}, 77, "512"}};
  g.edges = {{1, 2, 2.0}};
  ASSERT_TRUE(store_->ReplaceTopologicalGraph("m", g, kT0).ok());
  g.nodes.pop_back();
  g.edges.clear();
  ASSERT_TRUE(store_->ReplaceTopologicalGraph("m", g, kT0).ok());
  absl::StatusOr<TopologicalGraph> got = store_->GetTopologicalGraph("m");
  ASSERT_TRUE(got.ok());
  ASSERT_EQ(got->nodes.size(), 1u);
  EXPECT_THAT(got->nodes[0].keyframe_ids, ElementsAre(1, 2, 3));
  EXPECT_TRUE(got->edges.empty());
  EXPECT_EQ(got->build_time, kT0);
}

TEST_P(MapStoreConformanceTest, DeleteMapRemovesEveryLayer) {
  ASSERT_TRUE(store_->CreateMap(Map("m"), kT0).ok());
  ASSERT_TRUE(store_->AddTextObservations("m", {"r", 1}, {Obs("512", 1.0)}, nullptr, kT0).ok());
  Keyframe k;
  k.id = 1;
  ASSERT_TRUE(store_->AddKeyframes("m", {}, {k}, kT0).ok());
  ASSERT_TRUE(store_->DeleteMap("m").ok());
  ASSERT_TRUE(store_->CreateMap(Map("m"), kT0).ok());
  EXPECT_TRUE(store_->ListTextObservations("m", {10, ""})->items.empty());
  EXPECT_TRUE(store_->ListKeyframes("m", {10, ""})->items.empty());
  EXPECT_FALSE(
      store_->AddTextObservations("m", {"r", 1}, {Obs("512", 1.0)}, nullptr, kT0)->replayed);
  EXPECT_EQ(store_->GetMap("m")->keyframe_count, 0);
}

}  // namespace
}  // namespace signmap::semantic_map::testing
