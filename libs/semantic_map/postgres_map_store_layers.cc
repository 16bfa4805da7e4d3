// PostgresMapStore: keyframes, map points, occupancy grids and the
// topological graph (maps, observations and landmarks are in
// postgres_map_store.cc).
#include "libs/common/status_macros.h"
#include "libs/semantic_map/postgres_map_store.h"
#include "libs/semantic_map/postgres_store_internal.h"

namespace signmap::semantic_map {

using pg::Params;
using pg::Result;
using pg::Transaction;
using namespace pg_internal;  // NOLINT: internal helpers

namespace {

// "keyframe" + the server's detail ("Key (map_id, id)=(m, 10) already exists.").
absl::Status Duplicate(const absl::Status& status, absl::string_view what) {
  return absl::AlreadyExistsError(absl::StrCat(what, " id already exists: ", status.message()));
}

}  // namespace

absl::StatusOr<BatchWriteResult> PostgresMapStore::AddKeyframes(
    absl::string_view map_id, const BatchKey& key, const std::vector<Keyframe>& keyframes,
    absl::Time now) {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(auto txn, Transaction::Begin(conn_.get()));
  RETURN_IF_ERROR(LockMap(map_id).status());
  ASSIGN_OR_RETURN(std::optional<BatchWriteResult> replay, ClaimRequest(map_id, "keyframes", key));
  if (replay.has_value()) return *replay;
  BatchWriteResult result;
  static const std::string kColumns = absl::StrCat(
      "map_id, ", kKeyframeColumns, ", bow_word_ids, bow_weights, scene_label, scene_activity, ",
      kKeyframeFeatureColumns);
  const absl::Status inserted = InsertRows(
      conn_.get(), absl::StrCat("INSERT INTO keyframes (", kColumns, ")"),
      ColumnCount(kColumns.c_str()), keyframes.size(), "", "add keyframes",
      [&](size_t i, Params& p) {
        const Keyframe& k = keyframes[i];
        BindKeyframePose(map_id, k, p);
        std::vector<int64_t> words;
        std::vector<double> weights;
        for (const auto& [word, weight] : k.bow_vector) {
          words.push_back(word);
          weights.push_back(weight);
        }
        p.IntArray(words).DoubleArray(weights).Text(k.scene_label).Double(k.scene_activity);
        BindKeyframeFeatures(k, p);
      });
  if (absl::IsAlreadyExists(inserted)) return Duplicate(inserted, "keyframe");
  RETURN_IF_ERROR(inserted);
  for (const Keyframe& k : keyframes) result.ids.push_back(k.id);
  RETURN_IF_ERROR(FinishRequest(map_id, key, result.ids));
  RETURN_IF_ERROR(TouchMap(map_id, now, 0, 0, static_cast<int64_t>(keyframes.size()), 0));
  if (const int64_t visual = CountVisual(keyframes); visual > 0) {
    RETURN_IF_ERROR(conn_
                        ->Exec("UPDATE maps SET visual_keyframe_count = visual_keyframe_count + "
                               "$1 WHERE map_id = $2",
                               Params().Int(visual).Text(map_id), "count visual keyframes")
                        .status());
  }
  RETURN_IF_ERROR(txn->Commit());
  return result;
}

absl::StatusOr<Page<Keyframe>> PostgresMapStore::ListKeyframes(absl::string_view map_id,
                                                               const PageRequest& page) {
  const std::string scope = absl::StrCat("keyframes/", map_id);
  ASSIGN_OR_RETURN(const int64_t after, PageStart(scope, page));
  absl::MutexLock lock(&mu_);
  RETURN_IF_ERROR(CheckMapExists(map_id));
  ASSIGN_OR_RETURN(
      Result r,
      conn_->Exec(absl::StrCat("SELECT ", kKeyframeColumns,
                               ", bow_word_ids, bow_weights, scene_label, scene_activity, ",
                               kKeyframeFeatureColumns,
                               " FROM keyframes WHERE map_id = $1 AND id > $2 ORDER BY id "
                               "LIMIT $3"),
                  Params().Text(map_id).Int(after).Int(Limit(page)), "list keyframes"));
  absl::Status corrupt;
  Page<Keyframe> out = ReadIdPage<Keyframe>(r, page, scope, [&](const PgRow& row) {
    Keyframe k = ReadKeyframe(row);
    constexpr int c = kKeyframeColumnCount;
    const std::vector<int64_t> words = row.result.IntArray(row.row, c);
    const std::vector<double> weights = row.result.DoubleArray(row.row, c + 1);
    for (size_t w = 0; w < words.size() && w < weights.size(); ++w) {
      k.bow_vector.emplace_back(static_cast<uint32_t>(words[w]), weights[w]);
    }
    k.scene_label = row.Text(c + 2);
    k.scene_activity = row.Double(c + 3);
    corrupt.Update(ReadKeyframeFeatures(row, c + 4, &k));
    return k;
  });
  RETURN_IF_ERROR(corrupt);
  return out;
}

absl::StatusOr<BatchWriteResult> PostgresMapStore::AddMapPoints(absl::string_view map_id,
                                                                const BatchKey& key,
                                                                const std::vector<MapPoint>& points,
                                                                absl::Time now) {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(auto txn, Transaction::Begin(conn_.get()));
  RETURN_IF_ERROR(LockMap(map_id).status());
  ASSIGN_OR_RETURN(std::optional<BatchWriteResult> replay, ClaimRequest(map_id, "map_points", key));
  if (replay.has_value()) return *replay;
  BatchWriteResult result;
  const absl::Status inserted =
      InsertRows(conn_.get(), absl::StrCat("INSERT INTO map_points (", kMapPointInsertColumns, ")"),
                 ColumnCount(kMapPointInsertColumns), points.size(), "", "add map points",
                 [&](size_t i, Params& p) { BindMapPoint(map_id, points[i], p); });
  if (absl::IsAlreadyExists(inserted)) return Duplicate(inserted, "map point");
  RETURN_IF_ERROR(inserted);
  for (const MapPoint& m : points) result.ids.push_back(m.id);
  RETURN_IF_ERROR(FinishRequest(map_id, key, result.ids));
  RETURN_IF_ERROR(TouchMap(map_id, now, 0, 0, 0, static_cast<int64_t>(points.size())));
  RETURN_IF_ERROR(txn->Commit());
  return result;
}

absl::StatusOr<Page<MapPoint>> PostgresMapStore::ListMapPoints(absl::string_view map_id,
                                                               const PageRequest& page) {
  const std::string scope = absl::StrCat("points/", map_id);
  ASSIGN_OR_RETURN(const int64_t after, PageStart(scope, page));
  absl::MutexLock lock(&mu_);
  RETURN_IF_ERROR(CheckMapExists(map_id));
  ASSIGN_OR_RETURN(
      Result r,
      conn_->Exec(absl::StrCat("SELECT ", kMapPointColumns,
                               ", keyframe_ids, descriptor FROM map_points WHERE map_id = $1 AND "
                               "id > $2 ORDER BY id LIMIT $3"),
                  Params().Text(map_id).Int(after).Int(Limit(page)), "list map points"));
  return ReadIdPage<MapPoint>(r, page, scope, [](const PgRow& row) {
    MapPoint p = ReadMapPoint(row);
    p.keyframe_ids = row.result.IntArray(row.row, kMapPointColumnCount);
    p.descriptor = row.Blob(kMapPointColumnCount + 1);
    return p;
  });
}

absl::StatusOr<OccupancyGrid> PostgresMapStore::PutOccupancyGrid(absl::string_view map_id,
                                                                 const OccupancyGrid& grid,
                                                                 absl::Time now) {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(auto txn, Transaction::Begin(conn_.get()));
  // The row lock makes "latest version + 1" safe across replicas.
  ASSIGN_OR_RETURN(const int64_t latest, LockMap(map_id));
  OccupancyGrid out = grid;
  out.version = latest + 1;
  out.update_time = FromMicros(Micros(now));
  Params values;
  BindGrid(map_id, grid, out.version, now, values);
  RETURN_IF_ERROR(
      conn_
          ->Exec(absl::StrCat("INSERT INTO occupancy_grids (", kGridInsertColumns, ") VALUES ",
                              pg::ValuesPlaceholders(1, ColumnCount(kGridInsertColumns))),
                 values, "put grid")
          .status());
  RETURN_IF_ERROR(conn_
                      ->Exec("UPDATE maps SET grid_version = $1, update_us = $2 WHERE map_id = $3",
                             Params().Int(out.version).Int(Micros(now)).Text(map_id),
                             "update grid version")
                      .status());
  RETURN_IF_ERROR(txn->Commit());
  return out;
}

absl::StatusOr<OccupancyGrid> PostgresMapStore::GetOccupancyGrid(absl::string_view map_id,
                                                                 int64_t version) {
  absl::MutexLock lock(&mu_);
  RETURN_IF_ERROR(CheckMapExists(map_id));
  ASSIGN_OR_RETURN(
      Result r,
      conn_->Exec(absl::StrCat("SELECT ", kGridColumns,
                               " FROM occupancy_grids WHERE map_id = $1 AND ($2::BIGINT = 0 OR "
                               "version = $2::BIGINT) ORDER BY version DESC LIMIT 1"),
                  Params().Text(map_id).Int(version), "get grid"));
  if (r.rows() == 0) return GridNotFound(map_id, version);
  return ReadGrid(PgRow{r, 0});
}

absl::StatusOr<TopologicalGraph> PostgresMapStore::GetTopologicalGraph(absl::string_view map_id) {
  absl::MutexLock lock(&mu_);
  // One snapshot for the three reads: a concurrent replace is seen whole or not at all.
  ASSIGN_OR_RETURN(
      auto txn, Transaction::Begin(conn_.get(), "BEGIN ISOLATION LEVEL REPEATABLE READ READ ONLY"));
  RETURN_IF_ERROR(CheckMapExists(map_id));
  TopologicalGraph graph;
  ASSIGN_OR_RETURN(Result built, conn_->Exec("SELECT build_us FROM topo_graphs WHERE map_id = $1",
                                             Params().Text(map_id), "get graph"));
  if (built.rows() == 0) return graph;
  graph.build_time = FromMicros(built.Int(0, 0));
  ASSIGN_OR_RETURN(Result nodes,
                   conn_->Exec(absl::StrCat("SELECT ", kTopoNodeColumns,
                                            " FROM topo_nodes WHERE map_id = $1 ORDER BY id"),
                               Params().Text(map_id), "get graph nodes"));
  for (int i = 0; i < nodes.rows(); ++i) {
    TopoNode& n = graph.nodes.emplace_back(ReadTopoNode(PgRow{nodes, i}));
    n.keyframe_ids = nodes.IntArray(i, kTopoNodeKeyframeIdsColumn);
  }
  ASSIGN_OR_RETURN(Result edges,
                   conn_->Exec("SELECT from_id, to_id, length_m FROM topo_edges WHERE map_id = $1 "
                               "ORDER BY from_id, to_id",
                               Params().Text(map_id), "get graph edges"));
  for (int i = 0; i < edges.rows(); ++i) {
    graph.edges.push_back({edges.Int(i, 0), edges.Int(i, 1), edges.Double(i, 2)});
  }
  RETURN_IF_ERROR(txn->Commit());
  return graph;
}

absl::Status PostgresMapStore::ReplaceTopologicalGraph(absl::string_view map_id,
                                                       const TopologicalGraph& graph,
                                                       absl::Time now) {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(auto txn, Transaction::Begin(conn_.get()));
  RETURN_IF_ERROR(LockMap(map_id).status());
  for (const char* sql :
       {"DELETE FROM topo_nodes WHERE map_id = $1", "DELETE FROM topo_edges WHERE map_id = $1"}) {
    RETURN_IF_ERROR(conn_->Exec(sql, Params().Text(map_id), "clear graph").status());
  }
  RETURN_IF_ERROR(conn_
                      ->Exec("INSERT INTO topo_graphs (map_id, build_us) VALUES ($1, $2) "
                             "ON CONFLICT (map_id) DO UPDATE SET build_us = EXCLUDED.build_us",
                             Params().Text(map_id).Int(Micros(graph.build_time)), "store graph")
                      .status());
  RETURN_IF_ERROR(
      InsertRows(conn_.get(), absl::StrCat("INSERT INTO topo_nodes (", kTopoNodeInsertColumns, ")"),
                 ColumnCount(kTopoNodeInsertColumns), graph.nodes.size(), "", "store graph nodes",
                 [&](size_t i, Params& p) { BindTopoNode(map_id, graph.nodes[i], p); }));
  // Duplicate edges collapse to one, as SQLite's INSERT OR REPLACE does.
  RETURN_IF_ERROR(InsertRows(
      conn_.get(), absl::StrCat("INSERT INTO topo_edges (", kTopoEdgeInsertColumns, ")"),
      ColumnCount(kTopoEdgeInsertColumns), graph.edges.size(), "ON CONFLICT DO NOTHING",
      "store graph edges", [&](size_t i, Params& p) { BindTopoEdge(map_id, graph.edges[i], p); }));
  RETURN_IF_ERROR(conn_
                      ->Exec("UPDATE maps SET update_us = $1 WHERE map_id = $2",
                             Params().Int(Micros(now)).Text(map_id), "touch map")
                      .status());
  return txn->Commit();
}

}  // namespace signmap::semantic_map
