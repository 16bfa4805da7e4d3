#include "libs/semantic_map/postgres_map_store.h"

#include <algorithm>
#include <unordered_map>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/semantic_map/postgres_store_internal.h"

namespace signmap::semantic_map {
namespace {

using pg::Params;
using pg::Result;
using pg::Transaction;
using namespace pg_internal;  // NOLINT: internal helpers

// Schema migrations; entry v brings version v to v + 1. Append only: a
// released migration is never edited. Mirrors the SQLite schema; layers
// reference their map with ON DELETE CASCADE, so DeleteMap is one statement.
const std::vector<std::string>& Migrations() {
  static const auto* kMigrations = new std::vector<std::string>{
      R"sql(
CREATE TABLE maps (
  map_id TEXT COLLATE "C" PRIMARY KEY, display_name TEXT NOT NULL,
  create_us BIGINT NOT NULL, update_us BIGINT NOT NULL,
  observation_count BIGINT NOT NULL DEFAULT 0, landmark_count BIGINT NOT NULL DEFAULT 0,
  keyframe_count BIGINT NOT NULL DEFAULT 0, map_point_count BIGINT NOT NULL DEFAULT 0,
  grid_version BIGINT NOT NULL DEFAULT 0);
CREATE TABLE text_observations (
  id BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  map_id TEXT NOT NULL REFERENCES maps ON DELETE CASCADE, text TEXT NOT NULL,
  confidence DOUBLE PRECISION NOT NULL,
  cam_x DOUBLE PRECISION NOT NULL, cam_y DOUBLE PRECISION NOT NULL,
  cam_z DOUBLE PRECISION NOT NULL, cam_qw DOUBLE PRECISION NOT NULL,
  cam_qx DOUBLE PRECISION NOT NULL, cam_qy DOUBLE PRECISION NOT NULL,
  cam_qz DOUBLE PRECISION NOT NULL,
  x DOUBLE PRECISION NOT NULL, y DOUBLE PRECISION NOT NULL, z DOUBLE PRECISION NOT NULL,
  nx DOUBLE PRECISION NOT NULL, ny DOUBLE PRECISION NOT NULL, nz DOUBLE PRECISION NOT NULL,
  keyframe_id BIGINT NOT NULL, observe_us BIGINT NOT NULL);
CREATE INDEX text_observations_by_map ON text_observations (map_id, id);
CREATE TABLE text_landmarks (
  map_id TEXT NOT NULL REFERENCES maps ON DELETE CASCADE, id BIGINT NOT NULL,
  text TEXT NOT NULL, kind INTEGER NOT NULL,
  x DOUBLE PRECISION NOT NULL, y DOUBLE PRECISION NOT NULL, z DOUBLE PRECISION NOT NULL,
  nx DOUBLE PRECISION NOT NULL, ny DOUBLE PRECISION NOT NULL, nz DOUBLE PRECISION NOT NULL,
  confidence_sum DOUBLE PRECISION NOT NULL, observation_count BIGINT NOT NULL,
  first_us BIGINT NOT NULL, last_us BIGINT NOT NULL, observation_ids BIGINT[] NOT NULL,
  PRIMARY KEY (map_id, id));
CREATE TABLE keyframes (
  map_id TEXT NOT NULL REFERENCES maps ON DELETE CASCADE, id BIGINT NOT NULL,
  stamp_us BIGINT NOT NULL,
  x DOUBLE PRECISION NOT NULL, y DOUBLE PRECISION NOT NULL, z DOUBLE PRECISION NOT NULL,
  qw DOUBLE PRECISION NOT NULL, qx DOUBLE PRECISION NOT NULL, qy DOUBLE PRECISION NOT NULL,
  qz DOUBLE PRECISION NOT NULL,
  bow_word_ids BIGINT[] NOT NULL, bow_weights DOUBLE PRECISION[] NOT NULL,
  scene_label TEXT NOT NULL, scene_activity DOUBLE PRECISION NOT NULL,
  PRIMARY KEY (map_id, id));
CREATE TABLE map_points (
  map_id TEXT NOT NULL REFERENCES maps ON DELETE CASCADE, id BIGINT NOT NULL,
  x DOUBLE PRECISION NOT NULL, y DOUBLE PRECISION NOT NULL, z DOUBLE PRECISION NOT NULL,
  keyframe_ids BIGINT[] NOT NULL, PRIMARY KEY (map_id, id));
CREATE TABLE occupancy_grids (
  map_id TEXT NOT NULL REFERENCES maps ON DELETE CASCADE, version BIGINT NOT NULL,
  width INTEGER NOT NULL, height INTEGER NOT NULL, resolution_m DOUBLE PRECISION NOT NULL,
  origin_x DOUBLE PRECISION NOT NULL, origin_y DOUBLE PRECISION NOT NULL,
  origin_yaw DOUBLE PRECISION NOT NULL, cells BYTEA NOT NULL, update_us BIGINT NOT NULL,
  PRIMARY KEY (map_id, version));
CREATE TABLE topo_graphs (
  map_id TEXT PRIMARY KEY REFERENCES maps ON DELETE CASCADE, build_us BIGINT NOT NULL);
CREATE TABLE topo_nodes (
  map_id TEXT NOT NULL REFERENCES maps ON DELETE CASCADE, id BIGINT NOT NULL,
  kind INTEGER NOT NULL, place_type INTEGER NOT NULL,
  x DOUBLE PRECISION NOT NULL, y DOUBLE PRECISION NOT NULL, keyframe_ids BIGINT[] NOT NULL,
  landmark_id BIGINT NOT NULL, label TEXT NOT NULL, PRIMARY KEY (map_id, id));
CREATE TABLE topo_edges (
  map_id TEXT NOT NULL REFERENCES maps ON DELETE CASCADE, from_id BIGINT NOT NULL,
  to_id BIGINT NOT NULL, length_m DOUBLE PRECISION NOT NULL,
  PRIMARY KEY (map_id, from_id, to_id));
CREATE TABLE write_requests (
  map_id TEXT NOT NULL REFERENCES maps ON DELETE CASCADE, request_id TEXT NOT NULL,
  kind TEXT NOT NULL, fingerprint BIGINT NOT NULL, ids BIGINT[] NOT NULL,
  CONSTRAINT write_requests_unique PRIMARY KEY (map_id, request_id));
)sql",
      // 2: map point descriptors (empty = none).
      "ALTER TABLE map_points ADD COLUMN descriptor BYTEA NOT NULL DEFAULT ''::bytea;",
      // 3: landmark revision for replica-safe landmark caches.
      "ALTER TABLE maps ADD COLUMN landmark_revision BIGINT NOT NULL DEFAULT 0;",
      // 4: visual keyframe features (PackKeyframeFeatures' layout, map_types.h;
      // empty = none) and the camera id (empty = unknown).
      "ALTER TABLE keyframes ADD COLUMN features BYTEA NOT NULL DEFAULT ''::bytea;"
      "ALTER TABLE keyframes ADD COLUMN camera_id TEXT NOT NULL DEFAULT '';",
      // 5: the camera intrinsics of a visual keyframe (PackKeyframeCamera's
      // layout, map_types.h; empty = unknown) and the count of keyframes
      // with features per map, counted for the rows already stored.
      "ALTER TABLE keyframes ADD COLUMN camera BYTEA NOT NULL DEFAULT ''::bytea;"
      "ALTER TABLE maps ADD COLUMN visual_keyframe_count BIGINT NOT NULL DEFAULT 0;"
      "UPDATE maps SET visual_keyframe_count = (SELECT COUNT(*) FROM keyframes k "
      "WHERE k.map_id = maps.map_id AND octet_length(k.features) > 0);",
  };
  return *kMigrations;
}

}  // namespace

absl::Status PostgresMapStoreOptions::Validate() const {
  if (url.empty()) return absl::InvalidArgumentError("db_url: empty");
  if (connect_timeout_s < 0) return absl::InvalidArgumentError("connect_timeout_s: negative");
  return absl::OkStatus();
}

int PostgresMapStore::SchemaVersion() { return static_cast<int>(Migrations().size()); }

absl::StatusOr<std::unique_ptr<PostgresMapStore>> PostgresMapStore::Open(
    const PostgresMapStoreOptions& options) {
  RETURN_IF_ERROR(options.Validate());
  ASSIGN_OR_RETURN(
      std::unique_ptr<pg::Conn> conn,
      pg::Conn::Connect(options.url, options.connect_timeout_s, options.application_name));
  RETURN_IF_ERROR(pg::Migrate(conn.get(), Migrations()));
  return std::unique_ptr<PostgresMapStore>(new PostgresMapStore(std::move(conn)));
}

absl::Status PostgresMapStore::CheckMapExists(absl::string_view map_id) {
  ASSIGN_OR_RETURN(Result r, conn_->Exec("SELECT 1 FROM maps WHERE map_id = $1",
                                         Params().Text(map_id), "check map"));
  return r.rows() > 0 ? absl::OkStatus() : NotFound(map_id);
}

absl::StatusOr<int64_t> PostgresMapStore::LockMap(absl::string_view map_id) {
  ASSIGN_OR_RETURN(Result r, conn_->Exec("SELECT grid_version FROM maps WHERE map_id = $1 "
                                         "FOR UPDATE",
                                         Params().Text(map_id), "lock map"));
  if (r.rows() == 0) return NotFound(map_id);
  return r.Int(0, 0);
}

absl::StatusOr<int64_t> PostgresMapStore::LandmarkRevision(absl::string_view map_id) {
  ASSIGN_OR_RETURN(Result r, conn_->Exec("SELECT landmark_revision FROM maps WHERE map_id = $1",
                                         Params().Text(map_id), "read landmark revision"));
  if (r.rows() == 0) return NotFound(map_id);
  return r.Int(0, 0);
}

absl::Status PostgresMapStore::BumpLandmarkRevision(absl::string_view map_id) {
  return conn_
      ->Exec("UPDATE maps SET landmark_revision = landmark_revision + 1 WHERE map_id = $1",
             Params().Text(map_id), "bump landmark revision")
      .status();
}

absl::StatusOr<std::optional<BatchWriteResult>> PostgresMapStore::ClaimRequest(
    absl::string_view map_id, absl::string_view kind, const BatchKey& key) {
  if (key.request_id.empty()) return std::nullopt;
  // The primary key makes the claim atomic across replicas: a concurrent
  // claim of the same id waits for this transaction and then conflicts.
  ASSIGN_OR_RETURN(Result claimed,
                   conn_->Exec("INSERT INTO write_requests (map_id, request_id, kind, "
                               "fingerprint, ids) VALUES ($1, $2, $3, $4, '{}') "
                               "ON CONFLICT (map_id, request_id) DO NOTHING",
                               Params()
                                   .Text(map_id)
                                   .Text(key.request_id)
                                   .Text(kind)
                                   .Int(static_cast<int64_t>(key.fingerprint)),
                               "claim request id"));
  if (claimed.affected() == 1) return std::nullopt;
  ASSIGN_OR_RETURN(Result r,
                   conn_->Exec("SELECT kind, fingerprint, ids FROM write_requests "
                               "WHERE map_id = $1 AND request_id = $2",
                               Params().Text(map_id).Text(key.request_id), "find request id"));
  if (r.rows() == 0) {
    return absl::UnavailableError(
        absl::StrCat("request_id '", key.request_id, "' is being written concurrently; retry"));
  }
  return Replay(kind, key, r.Text(0, 0), static_cast<uint64_t>(r.Int(0, 1)), r.IntArray(0, 2));
}

absl::Status PostgresMapStore::FinishRequest(absl::string_view map_id, const BatchKey& key,
                                             const std::vector<int64_t>& ids) {
  if (key.request_id.empty()) return absl::OkStatus();
  return conn_
      ->Exec("UPDATE write_requests SET ids = $3 WHERE map_id = $1 AND request_id = $2",
             Params().Text(map_id).Text(key.request_id).IntArray(ids), "record request id")
      .status();
}

absl::Status PostgresMapStore::TouchMap(absl::string_view map_id, absl::Time now,
                                        int64_t observations, int64_t landmarks, int64_t keyframes,
                                        int64_t points) {
  return conn_
      ->Exec(
          "UPDATE maps SET update_us = $1, observation_count = observation_count + $2, "
          "landmark_count = landmark_count + $3, keyframe_count = keyframe_count + $4, "
          "map_point_count = map_point_count + $5 WHERE map_id = $6",
          Params()
              .Int(Micros(now))
              .Int(observations)
              .Int(landmarks)
              .Int(keyframes)
              .Int(points)
              .Text(map_id),
          "update map counts")
      .status();
}

absl::StatusOr<MapInfo> PostgresMapStore::CreateMap(const MapInfo& map, absl::Time now) {
  absl::MutexLock lock(&mu_);
  const absl::Status status =
      conn_
          ->Exec(
              "INSERT INTO maps (map_id, display_name, create_us, update_us) "
              "VALUES ($1, $2, $3, $3)",
              Params().Text(map.map_id).Text(map.display_name).Int(Micros(now)), "create map")
          .status();
  if (absl::IsAlreadyExists(status)) {
    return absl::AlreadyExistsError(absl::StrCat("map '", map.map_id, "' already exists"));
  }
  RETURN_IF_ERROR(status);
  MapInfo out;
  out.map_id = map.map_id;
  out.display_name = map.display_name;
  out.create_time = out.update_time = FromMicros(Micros(now));
  return out;
}

absl::StatusOr<MapInfo> PostgresMapStore::GetMap(absl::string_view map_id) {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(Result r,
                   conn_->Exec(absl::StrCat("SELECT ", kMapColumns, " FROM maps WHERE map_id = $1"),
                               Params().Text(map_id), "get map"));
  if (r.rows() == 0) return NotFound(map_id);
  return ReadMap(PgRow{r, 0});
}

absl::StatusOr<Page<MapInfo>> PostgresMapStore::ListMaps(const PageRequest& page) {
  std::string after;
  if (!page.page_token.empty()) {
    ASSIGN_OR_RETURN(after, DecodePageToken("maps", page.page_token));
  }
  absl::MutexLock lock(&mu_);
  // maps.map_id is COLLATE "C": byte order, as in SQLite, whatever the
  // database's locale (en_US would sort "a-b" after "ab").
  ASSIGN_OR_RETURN(Result r, conn_->Exec(absl::StrCat("SELECT ", kMapColumns,
                                                      " FROM maps WHERE map_id > $1 "
                                                      "ORDER BY map_id LIMIT $2"),
                                         Params().Text(after).Int(Limit(page)), "list maps"));
  std::vector<MapInfo> maps;
  for (int i = 0; i < r.rows(); ++i) maps.push_back(ReadMap(PgRow{r, i}));
  return FinishPage(std::move(maps), page, "maps", [](const MapInfo& m) { return m.map_id; });
}

absl::Status PostgresMapStore::DeleteMap(absl::string_view map_id) {
  absl::MutexLock lock(&mu_);
  // Every layer references maps ON DELETE CASCADE: one atomic statement.
  ASSIGN_OR_RETURN(Result r, conn_->Exec("DELETE FROM maps WHERE map_id = $1",
                                         Params().Text(map_id), "delete map"));
  return r.affected() > 0 ? absl::OkStatus() : NotFound(map_id);
}

absl::StatusOr<int64_t> PostgresMapStore::WriteLandmarks(
    absl::string_view map_id, const std::vector<TextLandmark>& landmarks) {
  // ON CONFLICT DO UPDATE may not touch a row twice in one statement.
  std::vector<const TextLandmark*> unique;
  std::unordered_map<int64_t, size_t> index;
  for (const TextLandmark& l : landmarks) {
    auto [it, fresh] = index.emplace(l.id, unique.size());
    if (fresh) {
      unique.push_back(&l);
    } else {
      unique[it->second] = &l;
    }
  }
  int64_t inserted = 0;
  RETURN_IF_ERROR(InsertRows(
      conn_.get(), absl::StrCat("INSERT INTO text_landmarks (", kLandmarkInsertColumns, ")"),
      ColumnCount(kLandmarkInsertColumns), unique.size(),
      "ON CONFLICT (map_id, id) DO UPDATE SET text = EXCLUDED.text, kind = EXCLUDED.kind, "
      "x = EXCLUDED.x, y = EXCLUDED.y, z = EXCLUDED.z, nx = EXCLUDED.nx, ny = EXCLUDED.ny, "
      "nz = EXCLUDED.nz, confidence_sum = EXCLUDED.confidence_sum, "
      "observation_count = EXCLUDED.observation_count, first_us = EXCLUDED.first_us, "
      "last_us = EXCLUDED.last_us, observation_ids = EXCLUDED.observation_ids "
      // xmax = 0 only for a freshly inserted row version.
      "RETURNING (xmax = 0)",
      "write landmarks", [&](size_t i, Params& p) { BindLandmark(map_id, *unique[i], p); },
      [&](const Result& r) {
        for (int i = 0; i < r.rows(); ++i) inserted += r.Bool(i, 0) ? 1 : 0;
      }));
  return inserted;
}

absl::StatusOr<BatchWriteResult> PostgresMapStore::AddTextObservations(
    absl::string_view map_id, const BatchKey& key, const std::vector<TextObservation>& observations,
    const LandmarkUpdateFn& update, absl::Time now) {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(auto txn, Transaction::Begin(conn_.get()));
  RETURN_IF_ERROR(LockMap(map_id).status());
  ASSIGN_OR_RETURN(std::optional<BatchWriteResult> replay,
                   ClaimRequest(map_id, "text_observations", key));
  if (replay.has_value()) return *replay;
  ASSIGN_OR_RETURN(const int64_t revision, LandmarkRevision(map_id));

  std::vector<TextObservation> stored = observations;
  BatchWriteResult result;
  RETURN_IF_ERROR(InsertRows(
      conn_.get(), absl::StrCat("INSERT INTO text_observations (", kObservationInsertColumns, ")"),
      ColumnCount(kObservationInsertColumns), stored.size(), "RETURNING id", "add observations",
      [&](size_t i, Params& p) { BindObservation(map_id, stored[i], p); },
      [&](const Result& r) {
        // The identity is drawn row by row in VALUES order, so the ids
        // ascend in request order; sorting does not rely on RETURNING order.
        std::vector<int64_t> ids;
        for (int i = 0; i < r.rows(); ++i) ids.push_back(r.Int(i, 0));
        std::sort(ids.begin(), ids.end());
        result.ids.insert(result.ids.end(), ids.begin(), ids.end());
      }));
  if (result.ids.size() != stored.size()) {
    return absl::InternalError("add observations: the server returned a wrong number of ids");
  }
  for (size_t i = 0; i < stored.size(); ++i) stored[i].id = result.ids[i];

  int64_t landmark_delta = 0;
  if (update) {
    ASSIGN_OR_RETURN(const LandmarkChanges changes, update(stored, revision));
    ASSIGN_OR_RETURN(const int64_t inserted, WriteLandmarks(map_id, changes.upserts));
    landmark_delta += inserted;
    if (!changes.deleted_ids.empty()) {
      ASSIGN_OR_RETURN(Result del, conn_->Exec("DELETE FROM text_landmarks WHERE map_id = $1 AND "
                                               "id = ANY($2::BIGINT[])",
                                               Params().Text(map_id).IntArray(changes.deleted_ids),
                                               "delete landmarks"));
      landmark_delta -= del.affected();
    }
  }
  RETURN_IF_ERROR(FinishRequest(map_id, key, result.ids));
  RETURN_IF_ERROR(TouchMap(map_id, now, static_cast<int64_t>(stored.size()), landmark_delta, 0, 0));
  RETURN_IF_ERROR(BumpLandmarkRevision(map_id));
  RETURN_IF_ERROR(txn->Commit());
  return result;
}

absl::StatusOr<Page<TextObservation>> PostgresMapStore::ListTextObservations(
    absl::string_view map_id, const PageRequest& page) {
  const std::string scope = absl::StrCat("observations/", map_id);
  ASSIGN_OR_RETURN(const int64_t after, PageStart(scope, page));
  absl::MutexLock lock(&mu_);
  RETURN_IF_ERROR(CheckMapExists(map_id));
  ASSIGN_OR_RETURN(
      Result r,
      conn_->Exec(absl::StrCat("SELECT ", kObservationColumns,
                               " FROM text_observations WHERE map_id = $1 AND id > $2 ORDER BY "
                               "id LIMIT $3"),
                  Params().Text(map_id).Int(after).Int(Limit(page)), "list observations"));
  return ReadIdPage<TextObservation>(r, page, scope, ReadObservation<PgRow>);
}

absl::StatusOr<Page<TextLandmark>> PostgresMapStore::ListTextLandmarks(absl::string_view map_id,
                                                                       const PageRequest& page) {
  const std::string scope = absl::StrCat("landmarks/", map_id);
  ASSIGN_OR_RETURN(const int64_t after, PageStart(scope, page));
  absl::MutexLock lock(&mu_);
  RETURN_IF_ERROR(CheckMapExists(map_id));
  ASSIGN_OR_RETURN(
      Result r,
      conn_->Exec(absl::StrCat("SELECT ", kLandmarkColumns,
                               ", observation_ids FROM text_landmarks WHERE map_id = $1 AND id > "
                               "$2 ORDER BY id LIMIT $3"),
                  Params().Text(map_id).Int(after).Int(Limit(page)), "list landmarks"));
  return ReadIdPage<TextLandmark>(r, page, scope, [](const PgRow& row) {
    TextLandmark l = ReadLandmark(row);
    l.observation_ids = row.result.IntArray(row.row, kLandmarkColumnCount);
    return l;
  });
}

absl::Status PostgresMapStore::ReplaceTextLandmarks(absl::string_view map_id,
                                                    const std::vector<TextLandmark>& landmarks,
                                                    absl::Time now,
                                                    int64_t expected_landmark_revision) {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(auto txn, Transaction::Begin(conn_.get()));
  RETURN_IF_ERROR(LockMap(map_id).status());
  ASSIGN_OR_RETURN(const int64_t revision, LandmarkRevision(map_id));
  RETURN_IF_ERROR(CheckExpectedRevision(map_id, expected_landmark_revision, revision));
  RETURN_IF_ERROR(conn_
                      ->Exec("DELETE FROM text_landmarks WHERE map_id = $1", Params().Text(map_id),
                             "delete landmarks")
                      .status());
  ASSIGN_OR_RETURN(const int64_t count, WriteLandmarks(map_id, landmarks));
  RETURN_IF_ERROR(conn_
                      ->Exec("UPDATE maps SET landmark_count = $1, update_us = $2 "
                             "WHERE map_id = $3",
                             Params().Int(count).Int(Micros(now)).Text(map_id),
                             "update landmark count")
                      .status());
  RETURN_IF_ERROR(BumpLandmarkRevision(map_id));
  return txn->Commit();
}

}  // namespace signmap::semantic_map
