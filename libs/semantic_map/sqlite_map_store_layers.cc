// SqliteMapStore: keyframes, map points, occupancy grids and the
// topological graph (maps, observations and landmarks are in
// sqlite_map_store.cc).
#include "libs/common/status_macros.h"
#include "libs/semantic_map/sqlite_map_store.h"
#include "libs/semantic_map/sqlite_store_internal.h"

namespace signmap::semantic_map {

using sqlite::Transaction;
using sqlite::UnpackInt64s;
using namespace sqlite_internal;  // NOLINT: internal helpers

absl::StatusOr<BatchWriteResult> SqliteMapStore::AddKeyframes(
    absl::string_view map_id, const BatchKey& key, const std::vector<Keyframe>& keyframes,
    absl::Time now) {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(auto txn, Transaction::Begin(db_.get()));
  RETURN_IF_ERROR(CheckMapExists(map_id));
  ASSIGN_OR_RETURN(std::optional<BatchWriteResult> replay, FindRequest(map_id, "keyframes", key));
  if (replay.has_value()) return *replay;
  BatchWriteResult result;
  {
    static const std::string kColumns =
        absl::StrCat("map_id, ", kKeyframeColumns, ", bow, scene_label, scene_activity, ",
                     kKeyframeFeatureColumns);
    static const std::string kSql = absl::StrCat("INSERT INTO keyframes (", kColumns, ") VALUES ",
                                                 RowPlaceholders(ColumnCount(kColumns.c_str())));
    ASSIGN_OR_RETURN(auto s, db_->Prepare(kSql.c_str()));
    for (const Keyframe& k : keyframes) {
      StmtValues values(s.get());
      BindKeyframePose(map_id, k, values);
      values.Bytes(PackBow(k.bow_vector)).Text(k.scene_label).Double(k.scene_activity);
      BindKeyframeFeatures(k, values);
      const absl::Status status = s->Run();
      if (absl::IsAlreadyExists(status)) {
        return absl::AlreadyExistsError(absl::StrCat("keyframe ", k.id, " already exists"));
      }
      RETURN_IF_ERROR(status);
      s->Reset();
      result.ids.push_back(k.id);
    }
  }
  RETURN_IF_ERROR(RecordRequest(map_id, "keyframes", key, result.ids));
  RETURN_IF_ERROR(TouchMap(map_id, now, 0, 0, static_cast<int64_t>(keyframes.size()), 0));
  if (const int64_t visual = CountVisual(keyframes); visual > 0) {
    ASSIGN_OR_RETURN(auto u, db_->Prepare("UPDATE maps SET visual_keyframe_count = "
                                          "visual_keyframe_count + ? WHERE map_id = ?"));
    u->Bind(1, visual).BindText(2, map_id);
    RETURN_IF_ERROR(u->Run());
  }
  RETURN_IF_ERROR(txn->Commit());
  return result;
}

absl::StatusOr<Page<Keyframe>> SqliteMapStore::ListKeyframes(absl::string_view map_id,
                                                             const PageRequest& page) {
  const std::string scope = absl::StrCat("keyframes/", map_id);
  ASSIGN_OR_RETURN(const int64_t after, PageStart(scope, page));
  absl::MutexLock lock(&mu_);
  RETURN_IF_ERROR(CheckMapExists(map_id));
  static const std::string kSql =
      absl::StrCat("SELECT ", kKeyframeColumns,
                   ", bow, scene_label, scene_activity, ", kKeyframeFeatureColumns,
                   " FROM keyframes WHERE map_id = ? AND id > ? ORDER BY id LIMIT ?");
  ASSIGN_OR_RETURN(auto s, db_->Prepare(kSql.c_str()));
  s->BindText(1, map_id).Bind(2, after).Bind(3, Limit(page));
  absl::Status corrupt;
  ASSIGN_OR_RETURN(
      Page<Keyframe> out, ReadIdPage<Keyframe>(s.get(), page, scope, [&](const sqlite::Stmt& row) {
    Keyframe k = ReadKeyframe(row);
    constexpr int c = kKeyframeColumnCount;
    k.bow_vector = UnpackBow(row.Blob(c));
    k.scene_label = row.Text(c + 1);
    k.scene_activity = row.Double(c + 2);
    corrupt.Update(ReadKeyframeFeatures(row, c + 3, &k));
    return k;
  }));
  RETURN_IF_ERROR(corrupt);
  return out;
}

absl::StatusOr<BatchWriteResult> SqliteMapStore::AddMapPoints(absl::string_view map_id,
                                                              const BatchKey& key,
                                                              const std::vector<MapPoint>& points,
                                                              absl::Time now) {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(auto txn, Transaction::Begin(db_.get()));
  RETURN_IF_ERROR(CheckMapExists(map_id));
  ASSIGN_OR_RETURN(std::optional<BatchWriteResult> replay, FindRequest(map_id, "map_points", key));
  if (replay.has_value()) return *replay;
  BatchWriteResult result;
  {
    static const std::string kSql =
        absl::StrCat("INSERT INTO map_points (", kMapPointInsertColumns, ") VALUES ",
                     RowPlaceholders(ColumnCount(kMapPointInsertColumns)));
    ASSIGN_OR_RETURN(auto s, db_->Prepare(kSql.c_str()));
    for (const MapPoint& p : points) {
      StmtValues values(s.get());
      BindMapPoint(map_id, p, values);
      const absl::Status status = s->Run();
      if (absl::IsAlreadyExists(status)) {
        return absl::AlreadyExistsError(absl::StrCat("map point ", p.id, " already exists"));
      }
      RETURN_IF_ERROR(status);
      s->Reset();
      result.ids.push_back(p.id);
    }
  }
  RETURN_IF_ERROR(RecordRequest(map_id, "map_points", key, result.ids));
  RETURN_IF_ERROR(TouchMap(map_id, now, 0, 0, 0, static_cast<int64_t>(points.size())));
  RETURN_IF_ERROR(txn->Commit());
  return result;
}

absl::StatusOr<Page<MapPoint>> SqliteMapStore::ListMapPoints(absl::string_view map_id,
                                                             const PageRequest& page) {
  const std::string scope = absl::StrCat("points/", map_id);
  ASSIGN_OR_RETURN(const int64_t after, PageStart(scope, page));
  absl::MutexLock lock(&mu_);
  RETURN_IF_ERROR(CheckMapExists(map_id));
  static const std::string kSql =
      absl::StrCat("SELECT ", kMapPointColumns,
                   ", keyframe_ids, descriptor FROM map_points WHERE map_id = ? AND id > ? ORDER "
                   "BY id LIMIT ?");
  ASSIGN_OR_RETURN(auto s, db_->Prepare(kSql.c_str()));
  s->BindText(1, map_id).Bind(2, after).Bind(3, Limit(page));
  return ReadIdPage<MapPoint>(s.get(), page, scope, [](const sqlite::Stmt& row) {
    MapPoint p = ReadMapPoint(row);
    p.keyframe_ids = UnpackInt64s(row.Blob(kMapPointColumnCount));
    p.descriptor = row.Blob(kMapPointColumnCount + 1);
    return p;
  });
}

absl::StatusOr<OccupancyGrid> SqliteMapStore::PutOccupancyGrid(absl::string_view map_id,
                                                               const OccupancyGrid& grid,
                                                               absl::Time now) {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(auto txn, Transaction::Begin(db_.get()));
  OccupancyGrid out = grid;
  {
    ASSIGN_OR_RETURN(auto v, db_->Prepare("SELECT grid_version FROM maps WHERE map_id = ?"));
    v->BindText(1, map_id);
    ASSIGN_OR_RETURN(const bool row, v->Step());
    if (!row) return NotFound(map_id);
    out.version = v->Int(0) + 1;
  }
  out.update_time = FromMicros(Micros(now));
  {
    static const std::string kSql =
        absl::StrCat("INSERT INTO occupancy_grids (", kGridInsertColumns, ") VALUES ",
                     RowPlaceholders(ColumnCount(kGridInsertColumns)));
    ASSIGN_OR_RETURN(auto s, db_->Prepare(kSql.c_str()));
    StmtValues values(s.get());
    BindGrid(map_id, grid, out.version, now, values);
    RETURN_IF_ERROR(s->Run());
  }
  ASSIGN_OR_RETURN(auto u, db_->Prepare("UPDATE maps SET grid_version = ?, update_us = ? "
                                        "WHERE map_id = ?"));
  u->Bind(1, out.version).Bind(2, Micros(now)).BindText(3, map_id);
  RETURN_IF_ERROR(u->Run());
  RETURN_IF_ERROR(txn->Commit());
  return out;
}

absl::StatusOr<OccupancyGrid> SqliteMapStore::GetOccupancyGrid(absl::string_view map_id,
                                                               int64_t version) {
  absl::MutexLock lock(&mu_);
  RETURN_IF_ERROR(CheckMapExists(map_id));
  static const std::string kSql =
      absl::StrCat("SELECT ", kGridColumns,
                   " FROM occupancy_grids WHERE map_id = ? AND (? = 0 OR version = ?) ORDER BY "
                   "version DESC LIMIT 1");
  ASSIGN_OR_RETURN(auto s, db_->Prepare(kSql.c_str()));
  s->BindText(1, map_id).Bind(2, version).Bind(3, version);
  ASSIGN_OR_RETURN(const bool row, s->Step());
  if (!row) return GridNotFound(map_id, version);
  return ReadGrid(*s);
}

absl::StatusOr<TopologicalGraph> SqliteMapStore::GetTopologicalGraph(absl::string_view map_id) {
  absl::MutexLock lock(&mu_);
  RETURN_IF_ERROR(CheckMapExists(map_id));
  TopologicalGraph graph;
  {
    ASSIGN_OR_RETURN(auto s, db_->Prepare("SELECT build_us FROM topo_graphs WHERE map_id = ?"));
    s->BindText(1, map_id);
    ASSIGN_OR_RETURN(const bool row, s->Step());
    if (!row) return graph;
    graph.build_time = FromMicros(s->Int(0));
  }
  {
    static const std::string kSql =
        absl::StrCat("SELECT ", kTopoNodeColumns, " FROM topo_nodes WHERE map_id = ? ORDER BY id");
    ASSIGN_OR_RETURN(auto s, db_->Prepare(kSql.c_str()));
    s->BindText(1, map_id);
    while (true) {
      ASSIGN_OR_RETURN(const bool row, s->Step());
      if (!row) break;
      TopoNode& n = graph.nodes.emplace_back(ReadTopoNode(*s));
      n.keyframe_ids = UnpackInt64s(s->Blob(kTopoNodeKeyframeIdsColumn));
    }
  }
  ASSIGN_OR_RETURN(auto s, db_->Prepare("SELECT from_id, to_id, length_m FROM topo_edges WHERE "
                                        "map_id = ? ORDER BY from_id, to_id"));
  s->BindText(1, map_id);
  while (true) {
    ASSIGN_OR_RETURN(const bool row, s->Step());
    if (!row) break;
    graph.edges.push_back({s->Int(0), s->Int(1), s->Double(2)});
  }
  return graph;
}

absl::Status SqliteMapStore::ReplaceTopologicalGraph(absl::string_view map_id,
                                                     const TopologicalGraph& graph,
                                                     absl::Time now) {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(auto txn, Transaction::Begin(db_.get()));
  RETURN_IF_ERROR(CheckMapExists(map_id));
  for (const char* sql :
       {"DELETE FROM topo_nodes WHERE map_id = ?", "DELETE FROM topo_edges WHERE map_id = ?"}) {
    ASSIGN_OR_RETURN(auto s, db_->Prepare(sql));
    s->BindText(1, map_id);
    RETURN_IF_ERROR(s->Run());
  }
  {
    ASSIGN_OR_RETURN(auto s, db_->Prepare("INSERT OR REPLACE INTO topo_graphs (map_id, build_us) "
                                          "VALUES (?, ?)"));
    s->BindText(1, map_id).Bind(2, Micros(graph.build_time));
    RETURN_IF_ERROR(s->Run());
  }
  {
    static const std::string kSql =
        absl::StrCat("INSERT INTO topo_nodes (", kTopoNodeInsertColumns, ") VALUES ",
                     RowPlaceholders(ColumnCount(kTopoNodeInsertColumns)));
    ASSIGN_OR_RETURN(auto s, db_->Prepare(kSql.c_str()));
    for (const TopoNode& n : graph.nodes) {
      StmtValues values(s.get());
      BindTopoNode(map_id, n, values);
      RETURN_IF_ERROR(s->Run());
      s->Reset();
    }
  }
  {
    static const std::string kSql =
        absl::StrCat("INSERT OR REPLACE INTO topo_edges (", kTopoEdgeInsertColumns, ") VALUES ",
                     RowPlaceholders(ColumnCount(kTopoEdgeInsertColumns)));
    ASSIGN_OR_RETURN(auto s, db_->Prepare(kSql.c_str()));
    for (const TopoEdge& e : graph.edges) {
      StmtValues values(s.get());
      BindTopoEdge(map_id, e, values);
      RETURN_IF_ERROR(s->Run());
      s->Reset();
    }
  }
  ASSIGN_OR_RETURN(auto u, db_->Prepare("UPDATE maps SET update_us = ? WHERE map_id = ?"));
  u->Bind(1, Micros(now)).BindText(2, map_id);
  RETURN_IF_ERROR(u->Run());
  return txn->Commit();
}

}  // namespace signmap::semantic_map
