// SemanticMap — the map-service's domain logic, independent of gRPC.
//
// It validates request data (validation.h), keeps the text landmarks merged
// as observations arrive (paper 001 §IV-C), answers free-text place queries
// (§IV-D) and builds the topological graph, persisting everything through a
// MapStore (not owned).
//
// Merging: each observation batch runs the incremental TextLandmarkMerger
// (libs/text/observation_merge.h; r = 0.5 m, score ≥ 4, end gaps free — the
// paper's text, see DESIGN.md and libs/text/alignment.h for the footnote-5
// reading) and writes the changed landmarks in the batch's own transaction,
// so landmarks never lag behind acknowledged observations. Incremental
// merging is greedy and order dependent; RemergeLandmarks() recomputes all
// landmarks of a map with the deterministic batch merge.
//
// Caching: per map, the merger state and a PlaceIndex (search.h) are kept in
// memory, loaded lazily from the store. Every write to a map invalidates its
// index; a failed write drops the merger state so it is reloaded. Several
// processes (map-service replicas on one PostgreSQL database, or on one
// SQLite file) may write the same map: the cache remembers the map's
// landmark revision, each observation batch checks it inside the store's
// transaction (under the map's write lock) and, when another writer got in
// between, rolls back, reloads and retries (up to kMaxStaleRetries, then
// ABORTED); searches reload when the revision moved on, and a full re-merge
// replaces the landmarks only if no batch arrived while it computed.
//
// Thread safety: all methods may be called concurrently. Writes to one map
// are serialised by a per-map mutex; different maps proceed in parallel as
// far as the store allows.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "libs/semantic_map/map_store.h"
#include "libs/semantic_map/map_types.h"
#include "libs/semantic_map/topology.h"
#include "libs/text/observation_merge.h"
#include "libs/text/search.h"

namespace signmap::semantic_map {

struct SemanticMapOptions {
  // Merging; defaults are paper 001's (r = 0.5 m, min score 4, free end gaps).
  text::ObservationMergeOptions merge;
  // Place search scoring (Smith–Waterman with OCR confusions).
  text::SearchOptions search;
  // Topological graph construction.
  TopologyOptions topology;
  // Most items per batch write; larger batches are INVALID_ARGUMENT. 10,000
  // observations are ~1 MB on the wire, well inside the 16 MiB message limit.
  int max_batch_size = 10000;
  // List page sizes (AIP-158): 0 in a request means default_page_size;
  // larger requests are clamped to max_page_size.
  int default_page_size = 50;
  int max_page_size = 1000;
  // SearchPlaces results: 0 in a request means default_search_results;
  // larger requests are clamped to max_search_results.
  int default_search_results = 10;
  int max_search_results = 100;
  // Largest occupancy grid [cells]: 4096 × 4096 = 16 MiB, the message limit.
  int64_t max_grid_cells = 4096 * 4096;

  absl::Status Validate() const;
};

// One SearchPlaces hit.
struct PlaceResult {
  TextLandmark landmark;
  int score = 0;                  // Smith–Waterman score, ≥ 1
  double normalized_score = 0.0;  // score / best possible for the query, in [0, 1]
};

// Result of an observation batch.
struct ObservationBatchResult {
  std::vector<TextObservation> observations;  // as stored, with ids, request order
  // The landmarks now containing these observations (ascending ids).
  std::vector<TextLandmark> landmarks;
  bool replayed = false;  // the request id had been seen: nothing was written
};

class SemanticMap {
 public:
  // Retries of a write whose landmark cache turned out to be stale.
  static constexpr int kMaxStaleRetries = 8;

  using Clock = std::function<absl::Time()>;

  // `store` must outlive the SemanticMap. `clock` defaults to absl::Now.
  // INVALID_ARGUMENT when the options are invalid.
  static absl::StatusOr<std::unique_ptr<SemanticMap>> Create(MapStore* store,
                                                             SemanticMapOptions options,
                                                             Clock clock = nullptr);

  // Maps. CreateMap: INVALID_ARGUMENT for a bad id, ALREADY_EXISTS.
  absl::StatusOr<MapInfo> CreateMap(const MapInfo& map);
  absl::StatusOr<MapInfo> GetMap(absl::string_view map_id);
  absl::StatusOr<Page<MapInfo>> ListMaps(PageRequest page);
  absl::Status DeleteMap(absl::string_view map_id);

  // Validates, stores the batch, merges it into the landmarks and stores the
  // changed landmarks, atomically. An observe_time at the epoch is replaced
  // by the receive time. Errors: INVALID_ARGUMENT, NOT_FOUND,
  // FAILED_PRECONDITION (request id reused for another payload).
  absl::StatusOr<ObservationBatchResult> AddTextObservations(
      absl::string_view map_id, absl::string_view request_id,
      std::vector<TextObservation> observations);
  absl::StatusOr<Page<TextObservation>> ListTextObservations(absl::string_view map_id,
                                                             PageRequest page);
  absl::StatusOr<Page<TextLandmark>> ListTextLandmarks(absl::string_view map_id, PageRequest page);

  // Recomputes every landmark of the map from all its observations with the
  // deterministic batch merge; returns the new landmarks.
  absl::StatusOr<std::vector<TextLandmark>> RemergeLandmarks(absl::string_view map_id);

  // Ranks the map's landmarks against `query` (paper 001 §IV-D), best first;
  // only landmarks with a positive score. INVALID_ARGUMENT for an empty query
  // (after normalisation) or one longer than 256 bytes.
  absl::StatusOr<std::vector<PlaceResult>> SearchPlaces(absl::string_view map_id,
                                                        absl::string_view query, int max_results);

  absl::StatusOr<BatchWriteResult> AddKeyframes(absl::string_view map_id,
                                                absl::string_view request_id,
                                                std::vector<Keyframe> keyframes);
  // Pages of at most kMaxKeyframePageSize keyframes (they carry features).
  absl::StatusOr<Page<Keyframe>> ListKeyframes(absl::string_view map_id, PageRequest page);
  static constexpr int kMaxKeyframePageSize = 100;
  // The next_page_token of a ListKeyframes page that a caller cut short
  // after keyframe `keyframe_id` (e.g. to bound the encoded page size): the
  // next page starts with the first keyframe after it. The stores issue the
  // same tokens.
  static std::string KeyframePageTokenAfter(absl::string_view map_id, int64_t keyframe_id);
  absl::StatusOr<BatchWriteResult> AddMapPoints(absl::string_view map_id,
                                                absl::string_view request_id,
                                                std::vector<MapPoint> points);
  // Map points by ascending id.
  absl::StatusOr<Page<MapPoint>> ListMapPoints(absl::string_view map_id, PageRequest page);

  absl::StatusOr<OccupancyGrid> PutOccupancyGrid(absl::string_view map_id,
                                                 const OccupancyGrid& grid);
  absl::StatusOr<OccupancyGrid> GetOccupancyGrid(absl::string_view map_id, int64_t version);

  absl::StatusOr<TopologicalGraph> GetTopologicalGraph(absl::string_view map_id);
  // Builds the graph from the stored keyframes (ordered by stamp, then id)
  // and the landmarks of kind room number or name (the doorplates), stores
  // and returns it. FAILED_PRECONDITION with fewer than two keyframes.
  absl::StatusOr<TopologicalGraph> BuildTopologicalGraph(absl::string_view map_id);

  const SemanticMapOptions& options() const { return options_; }

 private:
  // What a landmark needs besides the merger's state.
  struct LandmarkExtras {
    Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();  // Σ confidence × normal
    absl::Time first_seen = absl::InfiniteFuture();
    absl::Time last_seen = absl::InfinitePast();
  };
  struct SearchSnapshot;
  struct MapState {
    absl::Mutex mu;
    bool loaded ABSL_GUARDED_BY(mu) = false;
    std::unique_ptr<text::TextLandmarkMerger> merger ABSL_GUARDED_BY(mu);
    std::unordered_map<int64_t, LandmarkExtras> extras ABSL_GUARDED_BY(mu);  // by landmark id
    std::shared_ptr<const SearchSnapshot> search ABSL_GUARDED_BY(mu);        // null = stale
    // The store's MapInfo::landmark_revision the cache reflects.
    int64_t landmark_revision ABSL_GUARDED_BY(mu) = -1;
  };

  SemanticMap(MapStore* store, SemanticMapOptions options, Clock clock);

  std::shared_ptr<MapState> State(absl::string_view map_id) ABSL_LOCKS_EXCLUDED(mu_);
  void DropState(absl::string_view map_id) ABSL_LOCKS_EXCLUDED(mu_);
  // Loads the landmarks of the map into `state` unless loaded.
  absl::Status EnsureLoaded(absl::string_view map_id, MapState* state)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(state->mu);
  // EnsureLoaded, after dropping the cache when the store's landmark revision
  // moved on (another replica wrote the map).
  absl::Status EnsureCurrent(absl::string_view map_id, MapState* state)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(state->mu);
  TextLandmark ToLandmark(const text::TextLandmark& merged, const LandmarkExtras& extras) const;
  // One full re-merge attempt; ABORTED when observations arrived meanwhile.
  absl::StatusOr<std::vector<TextLandmark>> RemergeOnce(absl::string_view map_id);
  PageRequest NormalizePage(PageRequest page) const;

  MapStore* const store_;
  const SemanticMapOptions options_;
  const Clock clock_;
  // Guards the registry only. Lock order: a MapState::mu before mu_.
  absl::Mutex mu_;
  std::unordered_map<std::string, std::shared_ptr<MapState>> states_ ABSL_GUARDED_BY(mu_);
};

}  // namespace signmap::semantic_map
