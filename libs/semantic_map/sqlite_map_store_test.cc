// SqliteMapStore: the MapStore conformance suite plus what is specific to
// SQLite (pragmas, reopening, integrity check, schema versions).
#include "libs/semantic_map/sqlite_map_store.h"

#include <sqlite3.h>

#include <fstream>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "libs/semantic_map/map_store_conformance.h"
#include "libs/semantic_map/migration_test_cases.h"

namespace signmap::semantic_map {
namespace {

using testing::MapStoreConformanceTest;
using testing::MapStoreFactory;

INSTANTIATE_TEST_SUITE_P(
    Engines, MapStoreConformanceTest,
    ::testing::Values(
        MapStoreFactory{"SqliteFile",
                        [](const std::string& dir) -> absl::StatusOr<std::unique_ptr<MapStore>> {
                          auto store = SqliteMapStore::Open({dir + "/map.db"});
                          if (!store.ok()) return store.status();
                          return std::unique_ptr<MapStore>(std::move(*store));
                        }},
        MapStoreFactory{"SqliteMemory",
                        [](const std::string&) -> absl::StatusOr<std::unique_ptr<MapStore>> {
                          auto store = SqliteMapStore::Open({":memory:"});
                          if (!store.ok()) return store.status();
                          return std::unique_ptr<MapStore>(std::move(*store));
                        }}),
    [](const ::testing::TestParamInfo<MapStoreFactory>& info) { return info.param.name; });

// A second connection reading the file as another process would.
std::string Pragma(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr);
  sqlite3_stmt* stmt = nullptr;
  std::string out;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK &&
      sqlite3_step(stmt) == SQLITE_ROW) {
    out = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return out;
}

class SqliteMapStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    path_ = dir_ + "/map.db";
  }
  void TearDown() override { testing::RemoveTree(dir_); }

  std::string dir_;
  std::string path_;
};

TEST_F(SqliteMapStoreTest, UsesWalAndKeepsDataAcrossReopen) {
  const absl::Time t0 = absl::FromUnixSeconds(1'700'000'000);
  {
    auto store = SqliteMapStore::Open({path_});
    ASSERT_TRUE(store.ok()) << store.status();
    MapInfo map;
    map.map_id = "office";
    ASSERT_TRUE((*store)->CreateMap(map, t0).ok());
    TextObservation o;
    o.text = "Room 512";
    ASSERT_TRUE((*store)->AddTextObservations("office", {"r1", 1}, {o}, nullptr, t0).ok());
    EXPECT_EQ(*(*store)->IntegrityCheck(), "ok");
  }
  EXPECT_EQ(Pragma(path_, "PRAGMA journal_mode"), "wal");  // persistent in the file
  EXPECT_EQ(Pragma(path_, "SELECT version FROM schema_version"),
            std::to_string(SqliteMapStore::SchemaVersion()));
  auto store = SqliteMapStore::Open({path_});
  ASSERT_TRUE(store.ok()) << store.status();
  absl::StatusOr<Page<TextObservation>> page = (*store)->ListTextObservations("office", {10, ""});
  ASSERT_TRUE(page.ok());
  ASSERT_EQ(page->items.size(), 1u);
  EXPECT_EQ(page->items[0].text, "Room 512");
  TextObservation o;
  o.text = "Room 512";
  EXPECT_TRUE((*store)->AddTextObservations("office", {"r1", 1}, {o}, nullptr, t0)->replayed);
}

TEST_F(SqliteMapStoreTest, GarbageFileIsFailedPrecondition) {
  std::ofstream(path_) << std::string(8192, 'x');
  const absl::Status status = SqliteMapStore::Open({path_}).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition) << status;
}

TEST_F(SqliteMapStoreTest, CorruptPagesAreFailedPrecondition) {
  const absl::Time t0 = absl::FromUnixSeconds(1'700'000'000);
  {
    auto store = SqliteMapStore::Open({path_});
    ASSERT_TRUE(store.ok());
    MapInfo map;
    map.map_id = "office";
    ASSERT_TRUE((*store)->CreateMap(map, t0).ok());
    std::vector<TextObservation> batch(2000);
    for (size_t i = 0; i < batch.size(); ++i) batch[i].text = "Observation " + std::to_string(i);
    ASSERT_TRUE((*store)->AddTextObservations("office", {}, batch, nullptr, t0).ok());
  }
  ASSERT_EQ(Pragma(path_, "PRAGMA wal_checkpoint(TRUNCATE)"), "0");
  // Overwrite the middle of the file (b-tree pages of the observations),
  // leaving the header intact.
  std::fstream file(path_, std::ios::in | std::ios::out | std::ios::binary);
  file.seekp(0, std::ios::end);
  const std::streamoff size = file.tellp();
  ASSERT_GT(size, 16 * 4096);
  file.seekp(size / 2);
  const std::string junk(3 * 4096, '\x5a');
  file.write(junk.data(), junk.size());
  file.close();
  const absl::Status status = SqliteMapStore::Open({path_}).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition) << status;
}

TEST_F(SqliteMapStoreTest, NewerSchemaIsRefused) {
  ASSERT_TRUE(SqliteMapStore::Open({path_}).ok());
  Pragma(path_, "UPDATE schema_version SET version = 999");
  const absl::Status status = SqliteMapStore::Open({path_}).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition) << status;
  EXPECT_THAT(std::string(status.message()), ::testing::HasSubstr("999"));
}

// A file of schema version 3 (before keyframe features): made by a current
// store, then turned back into the version-3 layout (the two columns of
// migration 4 dropped, the version set to 3) as a map-service of that
// release left it. Opening it migrates to the current version and keeps
// every row; old keyframes have no features.
TEST_F(SqliteMapStoreTest, Version3FileMigratesKeepingRows) {
  const absl::Time t0 = absl::FromUnixSeconds(1'700'000'000);
  {
    auto store = SqliteMapStore::Open({path_});
    ASSERT_TRUE(store.ok()) << store.status();
    MapInfo map;
    map.map_id = "office";
    ASSERT_TRUE((*store)->CreateMap(map, t0).ok());
    Keyframe k;
    k.id = 4;
    k.stamp = t0;
    k.pose.position_m = {1.5, -2, 0};
    k.bow_vector = {{7, 0.5}};
    k.scene_label = "corridor";
    ASSERT_TRUE((*store)->AddKeyframes("office", {"old-kf", 5}, {k}, t0).ok());
    MapPoint p;
    p.id = 9;
    p.position_m = {1, 2, 3};
    p.keyframe_ids = {4};
    ASSERT_TRUE((*store)->AddMapPoints("office", {}, {p}, t0).ok());
  }
  ASSERT_EQ(SqliteMapStore::SchemaVersion(), 5);
  Pragma(path_, "ALTER TABLE keyframes DROP COLUMN camera");
  Pragma(path_, "ALTER TABLE maps DROP COLUMN visual_keyframe_count");
  Pragma(path_, "ALTER TABLE keyframes DROP COLUMN features");
  Pragma(path_, "ALTER TABLE keyframes DROP COLUMN camera_id");
  Pragma(path_, "UPDATE schema_version SET version = 3");
  ASSERT_EQ(Pragma(path_, "SELECT version FROM schema_version"), "3");
  ASSERT_EQ(Pragma(path_, "SELECT COUNT(*) FROM pragma_table_info('keyframes') WHERE name = "
                          "'features'"),
            "0");

  auto store = SqliteMapStore::Open({path_});
  ASSERT_TRUE(store.ok()) << store.status();
  EXPECT_EQ(Pragma(path_, "SELECT version FROM schema_version"), "5");
  absl::StatusOr<Page<Keyframe>> page = (*store)->ListKeyframes("office", {10, ""});
  ASSERT_TRUE(page.ok()) << page.status();
  ASSERT_EQ(page->items.size(), 1u);
  EXPECT_EQ(page->items[0].id, 4);
  EXPECT_EQ(page->items[0].scene_label, "corridor");
  EXPECT_EQ(page->items[0].pose.position_m, Eigen::Vector3d(1.5, -2, 0));
  EXPECT_TRUE(page->items[0].features.empty());
  EXPECT_EQ((*store)->ListMapPoints("office", {10, ""})->items.size(), 1u);
  EXPECT_EQ((*store)->GetMap("office")->keyframe_count, 1);
  // The old request id still replays; new keyframes get features.
  Keyframe k;
  k.id = 4;
  k.stamp = t0;
  k.pose.position_m = {1.5, -2, 0};
  k.bow_vector = {{7, 0.5}};
  k.scene_label = "corridor";
  EXPECT_TRUE((*store)->AddKeyframes("office", {"old-kf", 5}, {k}, t0)->replayed);
  Keyframe v;
  v.id = 5;
  v.features.resize(2);
  v.features[1].x_px = 12.5f;
  for (KeyframeFeature& f : v.features) f.descriptor.assign(kKeyframeDescriptorBytes, '\x5a');
  ASSERT_TRUE((*store)->AddKeyframes("office", {}, {v}, t0).ok());
  page = (*store)->ListKeyframes("office", {10, ""});
  ASSERT_TRUE(page.ok());
  ASSERT_EQ(page->items.size(), 2u);
  ASSERT_EQ(page->items[1].features.size(), 2u);
  EXPECT_EQ(page->items[1].features[1].x_px, 12.5f);
}

// A file of schema version 4 (keyframe features, but no camera intrinsics
// and no visual keyframe count): made by a current store, then turned back
// into the version-4 layout (the two columns of migration 5 dropped, the
// version set to 4). Opening it migrates to version 5, keeps every row byte
// for byte, counts the visual keyframes already stored, and new keyframes
// keep their intrinsics.
TEST_F(SqliteMapStoreTest, Version4FileMigratesKeepingRows) {
  const absl::Time t0 = absl::FromUnixSeconds(1'700'000'000);
  const testing::Version4Keyframes k = testing::MakeVersion4Keyframes(t0);
  {
    auto store = SqliteMapStore::Open({path_});
    ASSERT_TRUE(store.ok()) << store.status();
    MapInfo map;
    map.map_id = "office";
    ASSERT_TRUE((*store)->CreateMap(map, t0).ok());
    ASSERT_TRUE((*store)->AddKeyframes("office", {"v4-kf", 9}, {k.laser, k.visual}, t0).ok());
  }
  const std::string features_before =
      Pragma(path_, "SELECT hex(features) FROM keyframes WHERE id = 2");
  ASSERT_EQ(features_before.size(), 2 * 3 * kKeyframeFeatureBytes);
  Pragma(path_, "ALTER TABLE keyframes DROP COLUMN camera");
  Pragma(path_, "ALTER TABLE maps DROP COLUMN visual_keyframe_count");
  Pragma(path_, "UPDATE schema_version SET version = 4");
  ASSERT_EQ(Pragma(path_, "SELECT COUNT(*) FROM pragma_table_info('keyframes') WHERE name = "
                          "'camera'"),
            "0");

  auto store = SqliteMapStore::Open({path_});
  ASSERT_TRUE(store.ok()) << store.status();
  EXPECT_EQ(Pragma(path_, "SELECT version FROM schema_version"), "5");
  EXPECT_EQ(Pragma(path_, "SELECT hex(features) FROM keyframes WHERE id = 2"), features_before);
  testing::ExpectVersion4RowsMigrated(store->get(), k, t0);
}

// A features blob that is not a whole number of records is DATA_LOSS naming
// the keyframe, not a crash or a silently empty keyframe.
TEST_F(SqliteMapStoreTest, CorruptFeatureBlobIsDataLoss) {
  {
    auto store = SqliteMapStore::Open({path_});
    ASSERT_TRUE(store.ok());
    MapInfo map;
    map.map_id = "office";
    ASSERT_TRUE((*store)->CreateMap(map, absl::UnixEpoch()).ok());
    Keyframe k;
    k.id = 8;
    ASSERT_TRUE((*store)->AddKeyframes("office", {}, {k}, absl::UnixEpoch()).ok());
  }
  Pragma(path_, "UPDATE keyframes SET features = x'010203'");
  auto store = SqliteMapStore::Open({path_});
  ASSERT_TRUE(store.ok());
  const absl::Status status = (*store)->ListKeyframes("office", {10, ""}).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kDataLoss) << status;
  EXPECT_THAT(std::string(status.message()), ::testing::HasSubstr("keyframe 8"));
}

TEST_F(SqliteMapStoreTest, MissingDirectoryIsFailedPrecondition) {
  EXPECT_EQ(SqliteMapStore::Open({dir_ + "/no/such/dir/map.db"}).status().code(),
            absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(SqliteMapStore::Open({""}).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace signmap::semantic_map
