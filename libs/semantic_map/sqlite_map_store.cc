#include "libs/semantic_map/sqlite_map_store.h"

#include <algorithm>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/semantic_map/page_token.h"
#include "libs/semantic_map/sqlite_store_internal.h"

namespace signmap::semantic_map {
namespace {

using sqlite::Db;
using sqlite::PackInt64s;
using sqlite::Stmt;
using sqlite::Transaction;
using sqlite::UnpackInt64s;
using namespace sqlite_internal;  // NOLINT: internal helpers

// Schema migrations; entry v brings version v to v + 1. Append only: a
// released migration is never edited. Times are Unix microseconds.
const std::vector<std::string>& Migrations() {
  static const auto* kMigrations = new std::vector<std::string>{
      R"sql(
CREATE TABLE maps (
  map_id TEXT PRIMARY KEY, display_name TEXT NOT NULL,
  create_us INTEGER NOT NULL, update_us INTEGER NOT NULL,
  observation_count INTEGER NOT NULL DEFAULT 0, landmark_count INTEGER NOT NULL DEFAULT 0,
  keyframe_count INTEGER NOT NULL DEFAULT 0, map_point_count INTEGER NOT NULL DEFAULT 0,
  grid_version INTEGER NOT NULL DEFAULT 0) WITHOUT ROWID;
CREATE TABLE text_observations (
  id INTEGER PRIMARY KEY AUTOINCREMENT, map_id TEXT NOT NULL, text TEXT NOT NULL,
  confidence REAL NOT NULL,
  cam_x REAL, cam_y REAL, cam_z REAL, cam_qw REAL, cam_qx REAL, cam_qy REAL, cam_qz REAL,
  x REAL, y REAL, z REAL, nx REAL, ny REAL, nz REAL,
  keyframe_id INTEGER NOT NULL, observe_us INTEGER NOT NULL);
CREATE INDEX text_observations_by_map ON text_observations (map_id, id);
CREATE TABLE text_landmarks (
  map_id TEXT NOT NULL, id INTEGER NOT NULL, text TEXT NOT NULL, kind INTEGER NOT NULL,
  x REAL, y REAL, z REAL, nx REAL, ny REAL, nz REAL, confidence_sum REAL NOT NULL,
  observation_count INTEGER NOT NULL, first_us INTEGER NOT NULL, last_us INTEGER NOT NULL,
  observation_ids BLOB NOT NULL, PRIMARY KEY (map_id, id)) WITHOUT ROWID;
CREATE TABLE keyframes (
  map_id TEXT NOT NULL, id INTEGER NOT NULL, stamp_us INTEGER NOT NULL,
  x REAL, y REAL, z REAL, qw REAL, qx REAL, qy REAL, qz REAL,
  bow BLOB NOT NULL, scene_label TEXT NOT NULL, scene_activity REAL NOT NULL,
  PRIMARY KEY (map_id, id)) WITHOUT ROWID;
CREATE TABLE map_points (
  map_id TEXT NOT NULL, id INTEGER NOT NULL, x REAL, y REAL, z REAL,
  keyframe_ids BLOB NOT NULL, PRIMARY KEY (map_id, id)) WITHOUT ROWID;
CREATE TABLE occupancy_grids (
  map_id TEXT NOT NULL, version INTEGER NOT NULL, width INTEGER NOT NULL,
  height INTEGER NOT NULL, resolution_m REAL NOT NULL, origin_x REAL, origin_y REAL,
  origin_yaw REAL, cells BLOB NOT NULL, update_us INTEGER NOT NULL,
  PRIMARY KEY (map_id, version)) WITHOUT ROWID;
CREATE TABLE topo_graphs (map_id TEXT PRIMARY KEY, build_us INTEGER NOT NULL) WITHOUT ROWID;
CREATE TABLE topo_nodes (
  map_id TEXT NOT NULL, id INTEGER NOT NULL, kind INTEGER NOT NULL, place_type INTEGER NOT NULL,
  x REAL, y REAL, keyframe_ids BLOB NOT NULL, landmark_id INTEGER NOT NULL, label TEXT NOT NULL,
  PRIMARY KEY (map_id, id)) WITHOUT ROWID;
CREATE TABLE topo_edges (
  map_id TEXT NOT NULL, from_id INTEGER NOT NULL, to_id INTEGER NOT NULL, length_m REAL NOT NULL,
  PRIMARY KEY (map_id, from_id, to_id)) WITHOUT ROWID;
CREATE TABLE write_requests (
  map_id TEXT NOT NULL, request_id TEXT NOT NULL, kind TEXT NOT NULL,
  fingerprint INTEGER NOT NULL, ids BLOB NOT NULL,
  PRIMARY KEY (map_id, request_id)) WITHOUT ROWID;
)sql",
      // 2: map point descriptors (empty = none).
      "ALTER TABLE map_points ADD COLUMN descriptor BLOB NOT NULL DEFAULT x'';",
      // 3: landmark revision for replica-safe landmark caches.
      "ALTER TABLE maps ADD COLUMN landmark_revision INTEGER NOT NULL DEFAULT 0;",
      // 4: visual keyframe features (PackKeyframeFeatures' layout, map_types.h;
      // empty = none) and the camera id (empty = unknown).
      "ALTER TABLE keyframes ADD COLUMN features BLOB NOT NULL DEFAULT x'';"
      "ALTER TABLE keyframes ADD COLUMN camera_id TEXT NOT NULL DEFAULT '';",
      // 5: the camera intrinsics of a visual keyframe (PackKeyframeCamera's
      // layout, map_types.h; empty = unknown) and the count of keyframes
      // with features per map, counted for the rows already stored.
      "ALTER TABLE keyframes ADD COLUMN camera BLOB NOT NULL DEFAULT x'';"
      "ALTER TABLE maps ADD COLUMN visual_keyframe_count INTEGER NOT NULL DEFAULT 0;"
      "UPDATE maps SET visual_keyframe_count = (SELECT COUNT(*) FROM keyframes k "
      "WHERE k.map_id = maps.map_id AND length(k.features) > 0);",
  };
  return *kMigrations;
}

}  // namespace

absl::Status SqliteMapStoreOptions::Validate() const {
  if (path.empty()) return absl::InvalidArgumentError("db_path: empty");
  if (busy_timeout_ms < 0) return absl::InvalidArgumentError("busy_timeout_ms: negative");
  return absl::OkStatus();
}

int SqliteMapStore::SchemaVersion() { return static_cast<int>(Migrations().size()); }

absl::StatusOr<std::unique_ptr<SqliteMapStore>> SqliteMapStore::Open(
    const SqliteMapStoreOptions& options) {
  RETURN_IF_ERROR(options.Validate());
  ASSIGN_OR_RETURN(std::unique_ptr<Db> db, Db::Open(options.path));
  RETURN_IF_ERROR(db->Exec(absl::StrCat("PRAGMA busy_timeout = ", options.busy_timeout_ms)));
  if (options.check_integrity) {
    ASSIGN_OR_RETURN(const std::string result, db->QueryText("PRAGMA integrity_check"));
    if (result != "ok") {
      return absl::FailedPreconditionError(
          absl::StrCat("database ", options.path, " failed integrity_check: ", result));
    }
  }
  if (options.path != ":memory:") {
    ASSIGN_OR_RETURN(const std::string mode, db->QueryText("PRAGMA journal_mode = WAL"));
    if (mode != "wal") {
      return absl::FailedPreconditionError(absl::StrCat("journal_mode WAL refused: ", mode));
    }
  }
  RETURN_IF_ERROR(db->Exec("PRAGMA synchronous = FULL"));
  RETURN_IF_ERROR(sqlite::Migrate(db.get(), Migrations()));
  return std::unique_ptr<SqliteMapStore>(new SqliteMapStore(std::move(db)));
}

absl::StatusOr<std::string> SqliteMapStore::IntegrityCheck() {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(std::unique_ptr<Stmt> s, db_->Prepare("PRAGMA integrity_check"));
  std::string out;
  while (true) {
    ASSIGN_OR_RETURN(const bool row, s->Step());
    if (!row) break;
    absl::StrAppend(&out, out.empty() ? "" : "\n", s->Text(0));
  }
  return out;
}

absl::Status SqliteMapStore::CheckMapExists(absl::string_view map_id) {
  ASSIGN_OR_RETURN(auto s, db_->Prepare("SELECT 1 FROM maps WHERE map_id = ?"));
  s->BindText(1, map_id);
  ASSIGN_OR_RETURN(const bool row, s->Step());
  return row ? absl::OkStatus() : NotFound(map_id);
}

absl::StatusOr<int64_t> SqliteMapStore::LandmarkRevision(absl::string_view map_id) {
  ASSIGN_OR_RETURN(auto s, db_->Prepare("SELECT landmark_revision FROM maps WHERE map_id = ?"));
  s->BindText(1, map_id);
  ASSIGN_OR_RETURN(const bool row, s->Step());
  if (!row) return NotFound(map_id);
  return s->Int(0);
}

absl::Status SqliteMapStore::BumpLandmarkRevision(absl::string_view map_id) {
  ASSIGN_OR_RETURN(auto s, db_->Prepare("UPDATE maps SET landmark_revision = landmark_revision "
                                        "+ 1 WHERE map_id = ?"));
  s->BindText(1, map_id);
  return s->Run();
}

absl::StatusOr<std::optional<BatchWriteResult>> SqliteMapStore::FindRequest(
    absl::string_view map_id, absl::string_view kind, const BatchKey& key) {
  if (key.request_id.empty()) return std::nullopt;
  ASSIGN_OR_RETURN(auto s, db_->Prepare("SELECT kind, fingerprint, ids FROM write_requests "
                                        "WHERE map_id = ? AND request_id = ?"));
  s->BindText(1, map_id).BindText(2, key.request_id);
  ASSIGN_OR_RETURN(const bool row, s->Step());
  if (!row) return std::nullopt;
  return Replay(kind, key, s->Text(0), static_cast<uint64_t>(s->Int(1)), UnpackInt64s(s->Blob(2)));
}

absl::Status SqliteMapStore::RecordRequest(absl::string_view map_id, absl::string_view kind,
                                           const BatchKey& key, const std::vector<int64_t>& ids) {
  if (key.request_id.empty()) return absl::OkStatus();
  ASSIGN_OR_RETURN(auto s, db_->Prepare("INSERT INTO write_requests (map_id, request_id, kind, "
                                        "fingerprint, ids) VALUES (?, ?, ?, ?, ?)"));
  s->BindText(1, map_id).BindText(2, key.request_id).BindText(3, kind);
  s->Bind(4, static_cast<int64_t>(key.fingerprint)).BindBlob(5, PackInt64s(ids));
  return s->Run();
}

absl::Status SqliteMapStore::TouchMap(absl::string_view map_id, absl::Time now,
                                      int64_t observations, int64_t landmarks, int64_t keyframes,
                                      int64_t points) {
  ASSIGN_OR_RETURN(auto s,
                   db_->Prepare("UPDATE maps SET update_us = ?, observation_count = "
                                "observation_count + ?, landmark_count = landmark_count + ?, "
                                "keyframe_count = keyframe_count + ?, map_point_count = "
                                "map_point_count + ? WHERE map_id = ?"));
  s->Bind(1, Micros(now)).Bind(2, observations).Bind(3, landmarks).Bind(4, keyframes);
  s->Bind(5, points).BindText(6, map_id);
  return s->Run();
}

absl::StatusOr<MapInfo> SqliteMapStore::CreateMap(const MapInfo& map, absl::Time now) {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(auto s, db_->Prepare("INSERT INTO maps (map_id, display_name, create_us, "
                                        "update_us) VALUES (?, ?, ?, ?)"));
  s->BindText(1, map.map_id)
      .BindText(2, map.display_name)
      .Bind(3, Micros(now))
      .Bind(4, Micros(now));
  const absl::Status status = s->Run();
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

absl::StatusOr<MapInfo> SqliteMapStore::GetMap(absl::string_view map_id) {
  absl::MutexLock lock(&mu_);
  static const std::string kSql =
      absl::StrCat("SELECT ", kMapColumns, " FROM maps WHERE map_id = ?");
  ASSIGN_OR_RETURN(auto s, db_->Prepare(kSql.c_str()));
  s->BindText(1, map_id);
  ASSIGN_OR_RETURN(const bool row, s->Step());
  if (!row) return NotFound(map_id);
  return ReadMap(*s);
}

absl::StatusOr<Page<MapInfo>> SqliteMapStore::ListMaps(const PageRequest& page) {
  std::string after;
  if (!page.page_token.empty()) {
    ASSIGN_OR_RETURN(after, DecodePageToken("maps", page.page_token));
  }
  absl::MutexLock lock(&mu_);
  static const std::string kSql =
      absl::StrCat("SELECT ", kMapColumns, " FROM maps WHERE map_id > ? ORDER BY map_id LIMIT ?");
  ASSIGN_OR_RETURN(auto s, db_->Prepare(kSql.c_str()));
  s->BindText(1, after).Bind(2, Limit(page));
  std::vector<MapInfo> maps;
  while (true) {
    ASSIGN_OR_RETURN(const bool row, s->Step());
    if (!row) break;
    maps.push_back(ReadMap(*s));
  }
  return FinishPage(std::move(maps), page, "maps", [](const MapInfo& m) { return m.map_id; });
}

absl::Status SqliteMapStore::DeleteMap(absl::string_view map_id) {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(auto txn, Transaction::Begin(db_.get()));
  RETURN_IF_ERROR(CheckMapExists(map_id));
  // One statement per table; literal SQL so each is a cached statement.
  static const char* const kDeletes[] = {"DELETE FROM text_observations WHERE map_id = ?",
                                         "DELETE FROM text_landmarks WHERE map_id = ?",
                                         "DELETE FROM keyframes WHERE map_id = ?",
                                         "DELETE FROM map_points WHERE map_id = ?",
                                         "DELETE FROM occupancy_grids WHERE map_id = ?",
                                         "DELETE FROM topo_graphs WHERE map_id = ?",
                                         "DELETE FROM topo_nodes WHERE map_id = ?",
                                         "DELETE FROM topo_edges WHERE map_id = ?",
                                         "DELETE FROM write_requests WHERE map_id = ?",
                                         "DELETE FROM maps WHERE map_id = ?"};
  for (const char* sql : kDeletes) {
    ASSIGN_OR_RETURN(auto s, db_->Prepare(sql));
    s->BindText(1, map_id);
    RETURN_IF_ERROR(s->Run());
  }
  return txn->Commit();
}

absl::Status SqliteMapStore::WriteLandmark(absl::string_view map_id, const TextLandmark& l,
                                           bool* inserted) {
  ASSIGN_OR_RETURN(auto exists,
                   db_->Prepare("SELECT 1 FROM text_landmarks WHERE map_id = ? AND id = ?"));
  exists->BindText(1, map_id).Bind(2, l.id);
  ASSIGN_OR_RETURN(const bool found, exists->Step());
  *inserted = !found;
  static const std::string kSql =
      absl::StrCat("INSERT OR REPLACE INTO text_landmarks (", kLandmarkInsertColumns, ") VALUES ",
                   RowPlaceholders(ColumnCount(kLandmarkInsertColumns)));
  ASSIGN_OR_RETURN(auto s, db_->Prepare(kSql.c_str()));
  StmtValues values(s.get());
  BindLandmark(map_id, l, values);
  return s->Run();
}

absl::StatusOr<BatchWriteResult> SqliteMapStore::AddTextObservations(
    absl::string_view map_id, const BatchKey& key, const std::vector<TextObservation>& observations,
    const LandmarkUpdateFn& update, absl::Time now) {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(auto txn, Transaction::Begin(db_.get()));
  RETURN_IF_ERROR(CheckMapExists(map_id));
  ASSIGN_OR_RETURN(std::optional<BatchWriteResult> replay,
                   FindRequest(map_id, "text_observations", key));
  if (replay.has_value()) return *replay;
  ASSIGN_OR_RETURN(const int64_t revision, LandmarkRevision(map_id));

  std::vector<TextObservation> stored = observations;
  BatchWriteResult result;
  static const std::string kInsert =
      absl::StrCat("INSERT INTO text_observations (", kObservationInsertColumns, ") VALUES ",
                   RowPlaceholders(ColumnCount(kObservationInsertColumns)));
  ASSIGN_OR_RETURN(auto s, db_->Prepare(kInsert.c_str()));
  for (TextObservation& o : stored) {
    StmtValues values(s.get());
    BindObservation(map_id, o, values);
    RETURN_IF_ERROR(s->Run());
    s->Reset();
    o.id = sqlite3_last_insert_rowid(db_->handle());
    result.ids.push_back(o.id);
  }
  s.reset();

  int64_t landmark_delta = 0;
  if (update) {
    ASSIGN_OR_RETURN(const LandmarkChanges changes, update(stored, revision));
    for (const TextLandmark& l : changes.upserts) {
      bool inserted = false;
      RETURN_IF_ERROR(WriteLandmark(map_id, l, &inserted));
      landmark_delta += inserted ? 1 : 0;
    }
    ASSIGN_OR_RETURN(auto del,
                     db_->Prepare("DELETE FROM text_landmarks WHERE map_id = ? AND id = ?"));
    for (const int64_t id : changes.deleted_ids) {
      del->BindText(1, map_id).Bind(2, id);
      RETURN_IF_ERROR(del->Run());
      landmark_delta -= sqlite3_changes(db_->handle());
      del->Reset();
    }
  }
  RETURN_IF_ERROR(RecordRequest(map_id, "text_observations", key, result.ids));
  RETURN_IF_ERROR(TouchMap(map_id, now, static_cast<int64_t>(stored.size()), landmark_delta, 0, 0));
  RETURN_IF_ERROR(BumpLandmarkRevision(map_id));
  RETURN_IF_ERROR(txn->Commit());
  return result;
}

absl::StatusOr<Page<TextObservation>> SqliteMapStore::ListTextObservations(
    absl::string_view map_id, const PageRequest& page) {
  const std::string scope = absl::StrCat("observations/", map_id);
  ASSIGN_OR_RETURN(const int64_t after, PageStart(scope, page));
  absl::MutexLock lock(&mu_);
  RETURN_IF_ERROR(CheckMapExists(map_id));
  static const std::string kSql =
      absl::StrCat("SELECT ", kObservationColumns,
                   " FROM text_observations WHERE map_id = ? AND id > ? ORDER BY id LIMIT ?");
  ASSIGN_OR_RETURN(auto s, db_->Prepare(kSql.c_str()));
  s->BindText(1, map_id).Bind(2, after).Bind(3, Limit(page));
  return ReadIdPage<TextObservation>(s.get(), page, scope, ReadObservation<Stmt>);
}

absl::StatusOr<Page<TextLandmark>> SqliteMapStore::ListTextLandmarks(absl::string_view map_id,
                                                                     const PageRequest& page) {
  const std::string scope = absl::StrCat("landmarks/", map_id);
  ASSIGN_OR_RETURN(const int64_t after, PageStart(scope, page));
  absl::MutexLock lock(&mu_);
  RETURN_IF_ERROR(CheckMapExists(map_id));
  static const std::string kSql =
      absl::StrCat("SELECT ", kLandmarkColumns,
                   ", observation_ids FROM text_landmarks WHERE map_id = ? AND id > ? ORDER BY id "
                   "LIMIT ?");
  ASSIGN_OR_RETURN(auto s, db_->Prepare(kSql.c_str()));
  s->BindText(1, map_id).Bind(2, after).Bind(3, Limit(page));
  return ReadIdPage<TextLandmark>(s.get(), page, scope, [](const Stmt& row) {
    TextLandmark l = ReadLandmark(row);
    l.observation_ids = UnpackInt64s(row.Blob(kLandmarkColumnCount));
    return l;
  });
}

absl::Status SqliteMapStore::ReplaceTextLandmarks(absl::string_view map_id,
                                                  const std::vector<TextLandmark>& landmarks,
                                                  absl::Time now,
                                                  int64_t expected_landmark_revision) {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(auto txn, Transaction::Begin(db_.get()));
  RETURN_IF_ERROR(CheckMapExists(map_id));
  ASSIGN_OR_RETURN(const int64_t revision, LandmarkRevision(map_id));
  RETURN_IF_ERROR(CheckExpectedRevision(map_id, expected_landmark_revision, revision));
  {
    ASSIGN_OR_RETURN(auto s, db_->Prepare("DELETE FROM text_landmarks WHERE map_id = ?"));
    s->BindText(1, map_id);
    RETURN_IF_ERROR(s->Run());
  }
  for (const TextLandmark& l : landmarks) {
    bool inserted = false;
    RETURN_IF_ERROR(WriteLandmark(map_id, l, &inserted));
  }
  ASSIGN_OR_RETURN(auto s, db_->Prepare("UPDATE maps SET landmark_count = ?, update_us = ? "
                                        "WHERE map_id = ?"));
  s->Bind(1, static_cast<int64_t>(landmarks.size())).Bind(2, Micros(now)).BindText(3, map_id);
  RETURN_IF_ERROR(s->Run());
  RETURN_IF_ERROR(BumpLandmarkRevision(map_id));
  return txn->Commit();
}

}  // namespace signmap::semantic_map
