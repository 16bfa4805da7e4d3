// PostgresMapStore against a real PostgreSQL 15 server started by this test
// binary (postgres_test_server.h): the MapStore conformance suite, plus
// replicas, reconnects, schema versions and PostgreSQL-specific input.
//
// One server per test process (a gtest Environment stops it at the end, also
// after failures); each store gets a fresh database.
#include "libs/semantic_map/postgres_map_store.h"

#include <atomic>
#include <thread>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "libs/semantic_map/map_store_conformance.h"
#include "libs/semantic_map/map_store_factory.h"
#include "libs/semantic_map/migration_test_cases.h"
#include "libs/semantic_map/postgres_test_server.h"
#include "libs/semantic_map/replica_test_cases.h"

namespace signmap::semantic_map {
namespace {

using testing::MapStoreConformanceTest;
using testing::MapStoreFactory;
using testing::PostgresTestServer;

const absl::Time kT0 = absl::FromUnixSeconds(1'700'000'000);

// The process-wide server: started before the first test, stopped after the
// last (Environment::TearDown runs even when tests fail).
class PostgresEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    absl::StatusOr<std::unique_ptr<PostgresTestServer>> server = PostgresTestServer::Start();
    if (server.ok()) {
      server_ = std::move(*server);
    } else {
      status_ = server.status();
    }
  }
  void TearDown() override { server_.reset(); }

  // A URL to a fresh, empty database; the server's start error otherwise.
  absl::StatusOr<std::string> FreshDatabase() {
    if (server_ == nullptr) return status_;
    const std::string name = absl::StrCat("t", ++databases_);
    if (absl::Status s = server_->CreateDatabase(name); !s.ok()) return s;
    return server_->Url(name);
  }
  PostgresTestServer* server() { return server_.get(); }
  const absl::Status& status() const { return status_; }

 private:
  std::unique_ptr<PostgresTestServer> server_;
  absl::Status status_ = absl::FailedPreconditionError("PostgreSQL test server not started");
  int databases_ = 0;
};

PostgresEnvironment* const g_env =
    static_cast<PostgresEnvironment*>(::testing::AddGlobalTestEnvironment(new PostgresEnvironment));

absl::StatusOr<std::unique_ptr<PostgresMapStore>> OpenFresh() {
  absl::StatusOr<std::string> url = g_env->FreshDatabase();
  if (!url.ok()) return url.status();
  return PostgresMapStore::Open({*url});
}

INSTANTIATE_TEST_SUITE_P(Engines, MapStoreConformanceTest,
                         ::testing::Values(MapStoreFactory{
                             "Postgres",
                             [](const std::string&) -> absl::StatusOr<std::unique_ptr<MapStore>> {
                               auto store = OpenFresh();
                               if (!store.ok()) return store.status();
                               return std::unique_ptr<MapStore>(std::move(*store));
                             }}),
                         [](const ::testing::TestParamInfo<MapStoreFactory>& info) {
                           return info.param.name;
                         });

MapInfo Map(const std::string& id) {
  MapInfo m;
  m.map_id = id;
  return m;
}

TextObservation Obs(const std::string& text, double x) {
  TextObservation o;
  o.text = text;
  o.position_m = {x, 1.0, 1.5};
  o.observe_time = kT0;
  return o;
}

class PostgresMapStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<std::string> url = g_env->FreshDatabase();
    ASSERT_TRUE(url.ok()) << url.status();
    url_ = *url;
  }
  std::string url_;
};

// Two map-service replicas (two connections, two landmark caches) write and
// search the same map.
TEST_F(PostgresMapStoreTest, TwoReplicasSeeEachOthersMerges) {
  auto a = PostgresMapStore::Open({url_});
  auto b = PostgresMapStore::Open({url_});
  ASSERT_TRUE(a.ok() && b.ok());
  MapInfo map;
  map.map_id = "office";
  ASSERT_TRUE((*a)->CreateMap(map, kT0).ok());
  testing::ExpectReplicasShareMerges(a->get(), b->get());
}

// Two replicas (two stores = two connections) receive the same retried
// request at the same moment: it is stored once and both answer with the
// same ids.
TEST_F(PostgresMapStoreTest, TwoReplicasStoreARetriedRequestOnce) {
  auto a = PostgresMapStore::Open({url_});
  auto b = PostgresMapStore::Open({url_});
  ASSERT_TRUE(a.ok() && b.ok()) << a.status() << b.status();
  ASSERT_TRUE((*a)->CreateMap(Map("hotel-5f"), kT0).ok());
  constexpr int kRounds = 20;
  for (int round = 0; round < kRounds; ++round) {
    const BatchKey key{absl::StrCat("req-", round), 1000u + round};
    const std::vector<TextObservation> batch = {Obs(absl::StrCat("Room ", 500 + round), round)};
    std::atomic<int> ready{0};
    absl::StatusOr<BatchWriteResult> results[2];
    auto write = [&](MapStore* store, int i) {
      ++ready;
      while (ready.load() < 2) {
      }
      results[i] = store->AddTextObservations("hotel-5f", key, batch, nullptr, kT0);
    };
    std::thread ta(write, a->get(), 0), tb(write, b->get(), 1);
    ta.join();
    tb.join();
    ASSERT_TRUE(results[0].ok()) << results[0].status();
    ASSERT_TRUE(results[1].ok()) << results[1].status();
    EXPECT_EQ(results[0]->ids, results[1]->ids);
    EXPECT_NE(results[0]->replayed, results[1]->replayed) << "exactly one replica writes";
  }
  absl::StatusOr<MapInfo> info = (*b)->GetMap("hotel-5f");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->text_observation_count, kRounds);
  absl::StatusOr<Page<TextObservation>> all = (*a)->ListTextObservations("hotel-5f", {1000, ""});
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->items.size(), static_cast<size_t>(kRounds));
}

// Concurrent grid puts through two replicas get distinct, gap-free versions.
TEST_F(PostgresMapStoreTest, TwoReplicasNumberGridVersionsWithoutGaps) {
  auto a = PostgresMapStore::Open({url_});
  auto b = PostgresMapStore::Open({url_});
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_TRUE((*a)->CreateMap(Map("m"), kT0).ok());
  OccupancyGrid grid;
  grid.width = grid.height = 2;
  grid.cells = {0, 100, -1, 0};
  auto put = [&](MapStore* store) {
    for (int i = 0; i < 10; ++i) ASSERT_TRUE(store->PutOccupancyGrid("m", grid, kT0).ok());
  };
  std::thread ta(put, a->get()), tb(put, b->get());
  ta.join();
  tb.join();
  EXPECT_EQ((*a)->GetMap("m")->occupancy_grid_version, 20);
  for (int v = 1; v <= 20; ++v) EXPECT_TRUE((*b)->GetOccupancyGrid("m", v).ok()) << v;
}

// Replicas starting together migrate the fresh database once.
TEST_F(PostgresMapStoreTest, ConcurrentOpensMigrateOnce) {
  absl::Status statuses[4];
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) {
    threads.emplace_back([&, i] { statuses[i] = PostgresMapStore::Open({url_}).status(); });
  }
  for (std::thread& t : threads) t.join();
  for (const absl::Status& s : statuses) EXPECT_TRUE(s.ok()) << s;
}

TEST_F(PostgresMapStoreTest, KeepsDataAcrossReopenAndOverTheUnixSocket) {
  {
    auto store = PostgresMapStore::Open({url_});
    ASSERT_TRUE(store.ok());
    ASSERT_TRUE((*store)->CreateMap(Map("office"), kT0).ok());
    ASSERT_TRUE((*store)
                    ->AddTextObservations("office", {"r1", 1}, {Obs("Room 512", 1)}, nullptr, kT0)
                    .ok());
  }
  const std::string db = url_.substr(url_.rfind('/') + 1);
  absl::StatusOr<std::unique_ptr<MapStore>> store = OpenMapStore(g_env->server()->SocketUrl(db));
  ASSERT_TRUE(store.ok()) << store.status();
  absl::StatusOr<Page<TextObservation>> page = (*store)->ListTextObservations("office", {10, ""});
  ASSERT_TRUE(page.ok());
  ASSERT_EQ(page->items.size(), 1u);
  EXPECT_EQ(page->items[0].text, "Room 512");
  EXPECT_TRUE((*store)
                  ->AddTextObservations("office", {"r1", 1}, {Obs("Room 512", 1)}, nullptr, kT0)
                  ->replayed);
}

TEST_F(PostgresMapStoreTest, NewerSchemaIsRefused) {
  ASSERT_TRUE(PostgresMapStore::Open({url_}).ok());
  {
    auto conn = pg::Conn::Connect(url_, 10, "test");
    ASSERT_TRUE(conn.ok());
    ASSERT_TRUE((*conn)->ExecScript("UPDATE schema_version SET version = 999", "bump").ok());
  }
  const absl::Status status = PostgresMapStore::Open({url_}).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition) << status;
  EXPECT_THAT(std::string(status.message()), ::testing::HasSubstr("999"));
}

// A database of schema version 3 (before keyframe features): made by a
// current store, then turned back into the version-3 layout (migration 4's
// columns dropped, version 3). Opening it migrates and keeps every row.
TEST_F(PostgresMapStoreTest, Version3DatabaseMigratesKeepingRows) {
  {
    auto store = PostgresMapStore::Open({url_});
    ASSERT_TRUE(store.ok()) << store.status();
    ASSERT_TRUE((*store)->CreateMap(Map("office"), kT0).ok());
    Keyframe k;
    k.id = 4;
    k.stamp = kT0;
    k.pose.position_m = {1.5, -2, 0};
    k.scene_label = "corridor";
    ASSERT_TRUE((*store)->AddKeyframes("office", {"old-kf", 5}, {k}, kT0).ok());
  }
  ASSERT_EQ(PostgresMapStore::SchemaVersion(), 5);
  {
    auto conn = pg::Conn::Connect(url_, 10, "test");
    ASSERT_TRUE(conn.ok());
    ASSERT_TRUE((*conn)
                    ->ExecScript("ALTER TABLE keyframes DROP COLUMN camera;"
                                 "ALTER TABLE maps DROP COLUMN visual_keyframe_count;"
                                 "ALTER TABLE keyframes DROP COLUMN features;"
                                 "ALTER TABLE keyframes DROP COLUMN camera_id;"
                                 "UPDATE schema_version SET version = 3",
                                 "downgrade")
                    .ok());
  }
  auto store = PostgresMapStore::Open({url_});
  ASSERT_TRUE(store.ok()) << store.status();
  absl::StatusOr<Page<Keyframe>> page = (*store)->ListKeyframes("office", {10, ""});
  ASSERT_TRUE(page.ok()) << page.status();
  ASSERT_EQ(page->items.size(), 1u);
  EXPECT_EQ(page->items[0].scene_label, "corridor");
  EXPECT_EQ(page->items[0].pose.position_m, Eigen::Vector3d(1.5, -2, 0));
  EXPECT_TRUE(page->items[0].features.empty());
  Keyframe v;
  v.id = 5;
  v.camera_id = "cam";
  v.features.resize(3);
  for (KeyframeFeature& f : v.features) f.descriptor.assign(kKeyframeDescriptorBytes, '\0');
  v.features[2].map_point_id = 77;
  ASSERT_TRUE((*store)->AddKeyframes("office", {}, {v}, kT0).ok());
  page = (*store)->ListKeyframes("office", {10, ""});
  ASSERT_TRUE(page.ok());
  ASSERT_EQ(page->items.size(), 2u);
  EXPECT_EQ(page->items[1].features, v.features);
  EXPECT_EQ(page->items[1].camera_id, "cam");
}

// A database of schema version 4 (features, but no camera intrinsics and no
// visual keyframe count): migration 5's columns dropped, version 4.
// Opening it migrates, keeps every row (features equal), counts the visual
// keyframes already stored, and new keyframes keep their intrinsics.
TEST_F(PostgresMapStoreTest, Version4DatabaseMigratesKeepingRows) {
  const testing::Version4Keyframes k = testing::MakeVersion4Keyframes(kT0);
  {
    auto store = PostgresMapStore::Open({url_});
    ASSERT_TRUE(store.ok()) << store.status();
    ASSERT_TRUE((*store)->CreateMap(Map("office"), kT0).ok());
    ASSERT_TRUE((*store)->AddKeyframes("office", {"v4-kf", 9}, {k.laser, k.visual}, kT0).ok());
  }
  {
    auto conn = pg::Conn::Connect(url_, 10, "test");
    ASSERT_TRUE(conn.ok());
    ASSERT_TRUE((*conn)
                    ->ExecScript("ALTER TABLE keyframes DROP COLUMN camera;"
                                 "ALTER TABLE maps DROP COLUMN visual_keyframe_count;"
                                 "UPDATE schema_version SET version = 4",
                                 "downgrade")
                    .ok());
  }
  auto store = PostgresMapStore::Open({url_});
  ASSERT_TRUE(store.ok()) << store.status();
  testing::ExpectVersion4RowsMigrated(store->get(), k, kT0);
}

TEST_F(PostgresMapStoreTest, ReconnectsAfterTheConnectionIsKilled) {
  auto store = PostgresMapStore::Open({url_});
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE((*store)->CreateMap(Map("m"), kT0).ok());
  {
    auto admin = pg::Conn::Connect(url_, 10, "admin");
    ASSERT_TRUE(admin.ok());
    ASSERT_TRUE((*admin)
                    ->ExecScript("SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE "
                                 "application_name = 'signmap-map-service'",
                                 "terminate")
                    .ok());
  }
  // The call that meets the dead connection is UNAVAILABLE (clients retry);
  // the next one reconnects.
  const absl::Status first = (*store)->GetMap("m").status();
  EXPECT_TRUE(first.ok() || absl::IsUnavailable(first)) << first;
  EXPECT_TRUE((*store)->GetMap("m").ok());
}

TEST_F(PostgresMapStoreTest, NulInTextIsInvalidArgumentNotTruncated) {
  auto store = PostgresMapStore::Open({url_});
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE((*store)->CreateMap(Map("m"), kT0).ok());
  const absl::Status s =
      (*store)
          ->AddTextObservations("m", {}, {Obs(std::string("51\0002", 4), 0)}, nullptr, kT0)
          .status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
  EXPECT_EQ((*store)->GetMap("m")->text_observation_count, 0);
}

TEST_F(PostgresMapStoreTest, LargeBatchesAreChunkedInOneTransaction) {
  auto store = PostgresMapStore::Open({url_});
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE((*store)->CreateMap(Map("m"), kT0).ok());
  std::vector<TextObservation> batch;
  for (int i = 0; i < 10000; ++i) batch.push_back(Obs(absl::StrCat("Obs ", i), i * 0.01));
  absl::StatusOr<BatchWriteResult> written =
      (*store)->AddTextObservations("m", {}, batch, nullptr, kT0);
  ASSERT_TRUE(written.ok()) << written.status();
  ASSERT_EQ(written->ids.size(), batch.size());
  EXPECT_TRUE(std::is_sorted(written->ids.begin(), written->ids.end()));
  // Ids follow request order: observation i has the i-th id.
  absl::StatusOr<Page<TextObservation>> page = (*store)->ListTextObservations("m", {10000, ""});
  ASSERT_TRUE(page.ok());
  ASSERT_EQ(page->items.size(), batch.size());
  for (size_t i = 0; i < batch.size(); i += 997) {
    EXPECT_EQ(page->items[i].id, written->ids[i]);
    EXPECT_EQ(page->items[i].text, batch[i].text);
  }
}

TEST(PostgresMapStoreOptionsTest, BadUrlsFail) {
  EXPECT_EQ(PostgresMapStore::Open({""}).status().code(), absl::StatusCode::kInvalidArgument);
  // Nothing listens on port 1.
  PostgresMapStoreOptions options{"postgresql://postgres@127.0.0.1:1/x", 2};
  EXPECT_EQ(PostgresMapStore::Open(options).status().code(), absl::StatusCode::kUnavailable);
  EXPECT_TRUE(IsPostgresUrl("postgres://h/db"));
  EXPECT_FALSE(IsPostgresUrl("/var/lib/signmap/map.db"));
}

}  // namespace
}  // namespace signmap::semantic_map
