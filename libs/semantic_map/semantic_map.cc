#include "libs/semantic_map/semantic_map.h"

#include <algorithm>
#include <climits>
#include <cstring>
#include <set>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/semantic_map/page_token.h"
#include "libs/semantic_map/validation.h"

namespace signmap::semantic_map {

// An immutable search index over one map's landmarks, shared by concurrent
// queries; replaced (not mutated) after writes.
struct SemanticMap::SearchSnapshot {
  std::vector<TextLandmark> landmarks;
  text::PlaceIndex index;
};

namespace {

// FNV-1a, 64 bit: a stable fingerprint of a batch's payload (std::hash is
// not guaranteed stable across builds, and the fingerprint is persisted).
class Fingerprint {
 public:
  void Add(const void* data, size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < size; ++i) hash_ = (hash_ ^ bytes[i]) * 1099511628211ull;
  }
  void Add(absl::string_view s) {
    Add(static_cast<uint64_t>(s.size()));
    Add(s.data(), s.size());
  }
  void Add(double v) { Add(&v, sizeof v); }
  void Add(uint64_t v) { Add(&v, sizeof v); }
  void Add(int64_t v) { Add(&v, sizeof v); }
  void Add(const Eigen::Vector3d& v) {
    for (int k = 0; k < 3; ++k) Add(v[k]);
  }
  void Add(const Pose3D& p) {
    Add(p.position_m);
    Add(p.orientation.coeffs().x()), Add(p.orientation.coeffs().y());
    Add(p.orientation.coeffs().z()), Add(p.orientation.coeffs().w());
  }
  void Add(absl::Time t) { Add(absl::ToUnixMicros(t)); }
  uint64_t value() const { return hash_; }

 private:
  uint64_t hash_ = 14695981039346656037ull;
};

absl::Status CheckPositive(const char* name, int64_t value) {
  return value > 0 ? absl::OkStatus()
                   : absl::InvalidArgumentError(absl::StrCat(name, ": must be > 0"));
}

// Reads every page of a list.
template <typename T, typename ListFn>
absl::StatusOr<std::vector<T>> ListAll(ListFn list) {
  std::vector<T> all;
  PageRequest page{1000, ""};
  while (true) {
    ASSIGN_OR_RETURN(Page<T> result, list(page));
    for (T& item : result.items) all.push_back(std::move(item));
    if (result.next_page_token.empty()) return all;
    page.page_token = std::move(result.next_page_token);
  }
}

}  // namespace

absl::Status SemanticMapOptions::Validate() const {
  RETURN_IF_ERROR(merge.Validate());
  RETURN_IF_ERROR(search.Validate());
  RETURN_IF_ERROR(topology.Validate());
  RETURN_IF_ERROR(CheckPositive("max_batch_size", max_batch_size));
  RETURN_IF_ERROR(CheckPositive("default_page_size", default_page_size));
  RETURN_IF_ERROR(CheckPositive("max_page_size", max_page_size));
  RETURN_IF_ERROR(CheckPositive("default_search_results", default_search_results));
  RETURN_IF_ERROR(CheckPositive("max_search_results", max_search_results));
  RETURN_IF_ERROR(CheckPositive("max_grid_cells", max_grid_cells));
  if (default_page_size > max_page_size) {
    return absl::InvalidArgumentError("default_page_size: exceeds max_page_size");
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<SemanticMap>> SemanticMap::Create(MapStore* store,
                                                                 SemanticMapOptions options,
                                                                 Clock clock) {
  if (store == nullptr) return absl::InvalidArgumentError("store: null");
  RETURN_IF_ERROR(options.Validate());
  if (!clock) clock = [] { return absl::Now(); };
  return std::unique_ptr<SemanticMap>(new SemanticMap(store, std::move(options), std::move(clock)));
}

SemanticMap::SemanticMap(MapStore* store, SemanticMapOptions options, Clock clock)
    : store_(store), options_(std::move(options)), clock_(std::move(clock)) {}

std::shared_ptr<SemanticMap::MapState> SemanticMap::State(absl::string_view map_id) {
  absl::MutexLock lock(&mu_);
  std::shared_ptr<MapState>& state = states_[std::string(map_id)];
  if (state == nullptr) state = std::make_shared<MapState>();
  return state;
}

void SemanticMap::DropState(absl::string_view map_id) {
  absl::MutexLock lock(&mu_);
  states_.erase(std::string(map_id));
}

PageRequest SemanticMap::NormalizePage(PageRequest page) const {
  if (page.page_size <= 0) page.page_size = options_.default_page_size;
  page.page_size = std::min(page.page_size, options_.max_page_size);
  return page;
}

absl::Status SemanticMap::EnsureCurrent(absl::string_view map_id, MapState* state) {
  if (state->loaded) {
    absl::StatusOr<MapInfo> info = store_->GetMap(map_id);
    if (!info.ok()) {
      if (absl::IsNotFound(info.status())) DropState(map_id);
      return info.status();
    }
    if (info->landmark_revision != state->landmark_revision) {
      state->loaded = false;
      state->search.reset();
    }
  }
  return EnsureLoaded(map_id, state);
}

absl::Status SemanticMap::EnsureLoaded(absl::string_view map_id, MapState* state) {
  if (state->loaded) return absl::OkStatus();
  // The revision is read before the landmarks, so the cache is never older
  // than the revision it claims (a write in between only causes a retry).
  absl::StatusOr<MapInfo> info = store_->GetMap(map_id);
  if (!info.ok()) {
    if (absl::IsNotFound(info.status())) DropState(map_id);
    return info.status();
  }
  absl::StatusOr<std::vector<TextLandmark>> listed = ListAll<TextLandmark>(
      [&](const PageRequest& page) { return store_->ListTextLandmarks(map_id, page); });
  if (!listed.ok()) {
    // Do not keep (empty) state for ids that name no map.
    if (absl::IsNotFound(listed.status())) DropState(map_id);
    return listed.status();
  }
  const std::vector<TextLandmark>& stored = *listed;
  std::vector<text::TextLandmark> merged;
  merged.reserve(stored.size());
  state->extras.clear();
  for (const TextLandmark& l : stored) {
    text::TextLandmark& m = merged.emplace_back();
    m.text = l.text;
    m.position_map_m = l.position_m;
    m.confidence_sum = l.confidence_sum;
    m.observation_count = static_cast<int>(l.observation_count);
    m.observation_ids.assign(l.observation_ids.begin(), l.observation_ids.end());
    state->extras[l.id] = {l.normal * l.confidence_sum, l.first_seen_time, l.last_seen_time};
  }
  ASSIGN_OR_RETURN(text::TextLandmarkMerger merger,
                   text::TextLandmarkMerger::Create(options_.merge, std::move(merged)));
  state->merger = std::make_unique<text::TextLandmarkMerger>(std::move(merger));
  state->search.reset();
  state->landmark_revision = info->landmark_revision;
  state->loaded = true;
  return absl::OkStatus();
}

TextLandmark SemanticMap::ToLandmark(const text::TextLandmark& merged,
                                     const LandmarkExtras& extras) const {
  TextLandmark l;
  l.id = merged.observation_ids.front();
  l.text = merged.text;
  l.kind = ClassifyLandmarkText(merged.text);
  l.position_m = merged.position_map_m;
  l.normal =
      extras.normal_sum.norm() > 1e-12 ? extras.normal_sum.normalized() : Eigen::Vector3d::Zero();
  l.confidence_sum = merged.confidence_sum;
  l.observation_count = merged.observation_count;
  l.first_seen_time = extras.first_seen;
  l.last_seen_time = extras.last_seen;
  l.observation_ids.assign(merged.observation_ids.begin(), merged.observation_ids.end());
  return l;
}

absl::StatusOr<MapInfo> SemanticMap::CreateMap(const MapInfo& map) {
  RETURN_IF_ERROR(ValidateMapId(map.map_id));
  if (map.display_name.size() > 512) {
    return absl::InvalidArgumentError("map.display_name: longer than 512 bytes");
  }
  DropState(map.map_id);  // a map of the same id may have been deleted
  return store_->CreateMap(map, clock_());
}

absl::StatusOr<MapInfo> SemanticMap::GetMap(absl::string_view map_id) {
  RETURN_IF_ERROR(ValidateMapId(map_id));
  return store_->GetMap(map_id);
}

absl::StatusOr<Page<MapInfo>> SemanticMap::ListMaps(PageRequest page) {
  return store_->ListMaps(NormalizePage(std::move(page)));
}

absl::Status SemanticMap::DeleteMap(absl::string_view map_id) {
  RETURN_IF_ERROR(ValidateMapId(map_id));
  std::shared_ptr<MapState> state = State(map_id);
  absl::MutexLock lock(&state->mu);
  const absl::Status status = store_->DeleteMap(map_id);
  state->loaded = false;
  state->search.reset();
  DropState(map_id);
  return status;
}

absl::StatusOr<ObservationBatchResult> SemanticMap::AddTextObservations(
    absl::string_view map_id, absl::string_view request_id,
    std::vector<TextObservation> observations) {
  RETURN_IF_ERROR(ValidateMapId(map_id));
  RETURN_IF_ERROR(ValidateRequestId(request_id));
  RETURN_IF_ERROR(ValidateTextObservations(&observations, options_.max_batch_size));
  // The fingerprint covers the payload as sent, before defaults are filled
  // in, so a retry of a request without times matches its first attempt.
  Fingerprint fingerprint;
  for (const TextObservation& o : observations) {
    fingerprint.Add(o.text);
    fingerprint.Add(o.confidence);
    fingerprint.Add(o.camera_pose);
    fingerprint.Add(o.position_m);
    fingerprint.Add(o.normal);
    fingerprint.Add(o.source_keyframe_id);
    fingerprint.Add(o.observe_time);
  }
  const absl::Time now = clock_();
  for (TextObservation& o : observations) {
    if (o.observe_time == absl::UnixEpoch()) o.observe_time = now;
    // Stores keep microseconds; answer with what will be read back.
    o.observe_time = absl::FromUnixMicros(absl::ToUnixMicros(o.observe_time));
  }

  std::shared_ptr<MapState> state = State(map_id);
  absl::MutexLock lock(&state->mu);
  // Landmarks changed (by id) and absorbed by the attempt that committed.
  std::unordered_map<int64_t, text::TextLandmark> changed;
  std::set<int64_t> deleted;
  absl::StatusOr<BatchWriteResult> written = absl::UnknownError("not attempted");
  for (int attempt = 0;; ++attempt) {
    RETURN_IF_ERROR(EnsureLoaded(map_id, state.get()));
    changed.clear();
    deleted.clear();
    bool merger_touched = false;
    bool stale = false;
    int64_t written_revision = -1;
    // Runs inside the store's transaction: checks that no other writer
    // changed the landmarks since the cache was loaded, then merges each
    // stored observation and collects the landmarks it changed and absorbed.
    auto update = [&](const std::vector<TextObservation>& stored,
                      int64_t revision) -> absl::StatusOr<LandmarkChanges> {
      if (revision != state->landmark_revision) {
        stale = true;
        return absl::AbortedError(absl::StrCat("map '", std::string(map_id),
                                               "': landmarks written concurrently by another "
                                               "writer; retry"));
      }
      written_revision = revision + 1;
      merger_touched = true;
      for (const TextObservation& o : stored) {
        if (o.id > INT_MAX) return absl::ResourceExhaustedError("observation ids exhausted");
        ASSIGN_OR_RETURN(const int index, state->merger->Add({o.text, o.position_m, o.confidence},
                                                             static_cast<int>(o.id)));
        const text::TextLandmark& merged = state->merger->landmarks()[index];
        const int64_t front = merged.observation_ids.front();
        LandmarkExtras extras{o.confidence * o.normal, o.observe_time, o.observe_time};
        // Absorbed landmarks are the members that were landmark ids; their
        // extras fold into the result and their rows are deleted.
        for (const int member : merged.observation_ids) {
          if (member == o.id) continue;
          auto it = state->extras.find(member);
          if (it == state->extras.end()) continue;
          extras.normal_sum += it->second.normal_sum;
          extras.first_seen = std::min(extras.first_seen, it->second.first_seen);
          extras.last_seen = std::max(extras.last_seen, it->second.last_seen);
          if (member != front) {
            state->extras.erase(it);
            deleted.insert(member);
            changed.erase(member);
          }
        }
        state->extras[front] = extras;
        changed[front] = merged;
      }
      LandmarkChanges changes;
      for (const auto& [id, merged] : changed) {
        changes.upserts.push_back(ToLandmark(merged, state->extras[id]));
      }
      changes.deleted_ids.assign(deleted.begin(), deleted.end());
      return changes;
    };
    written = store_->AddTextObservations(map_id, {std::string(request_id), fingerprint.value()},
                                          observations, update, now);
    if (written.ok()) {
      if (!written->replayed) state->landmark_revision = written_revision;
      break;
    }
    // The merger may hold observations that were rolled back, or be stale:
    // reload it.
    if (merger_touched || stale) {
      state->loaded = false;
      state->search.reset();
    }
    if (!stale || attempt + 1 >= kMaxStaleRetries) return written.status();
  }
  ObservationBatchResult result;
  result.replayed = written->replayed;
  result.observations = std::move(observations);
  for (size_t i = 0; i < result.observations.size() && i < written->ids.size(); ++i) {
    result.observations[i].id = written->ids[i];
  }
  if (!written->replayed) {
    state->search.reset();
    for (const auto& [id, merged] : changed) {
      result.landmarks.push_back(ToLandmark(merged, state->extras[id]));
    }
  } else {
    const std::set<int64_t> ids(written->ids.begin(), written->ids.end());
    for (const text::TextLandmark& merged : state->merger->landmarks()) {
      for (const int member : merged.observation_ids) {
        if (ids.count(member) > 0) {
          result.landmarks.push_back(
              ToLandmark(merged, state->extras[merged.observation_ids.front()]));
          break;
        }
      }
    }
  }
  std::sort(result.landmarks.begin(), result.landmarks.end(),
            [](const TextLandmark& a, const TextLandmark& b) { return a.id < b.id; });
  return result;
}

absl::StatusOr<Page<TextObservation>> SemanticMap::ListTextObservations(absl::string_view map_id,
                                                                        PageRequest page) {
  RETURN_IF_ERROR(ValidateMapId(map_id));
  return store_->ListTextObservations(map_id, NormalizePage(std::move(page)));
}

absl::StatusOr<Page<TextLandmark>> SemanticMap::ListTextLandmarks(absl::string_view map_id,
                                                                  PageRequest page) {
  RETURN_IF_ERROR(ValidateMapId(map_id));
  return store_->ListTextLandmarks(map_id, NormalizePage(std::move(page)));
}

absl::StatusOr<std::vector<TextLandmark>> SemanticMap::RemergeLandmarks(absl::string_view map_id) {
  RETURN_IF_ERROR(ValidateMapId(map_id));
  std::shared_ptr<MapState> state = State(map_id);
  absl::MutexLock lock(&state->mu);
  for (int attempt = 0;; ++attempt) {
    absl::StatusOr<std::vector<TextLandmark>> landmarks = RemergeOnce(map_id);
    if (landmarks.ok() || !absl::IsAborted(landmarks.status()) ||
        attempt + 1 >= kMaxStaleRetries) {
      state->loaded = false;  // reloaded from the store on next use
      state->search.reset();
      return landmarks;
    }
  }
}

absl::StatusOr<std::vector<TextLandmark>> SemanticMap::RemergeOnce(absl::string_view map_id) {
  // Observations that arrive while the merge computes move the revision on:
  // the replacement is then refused (ABORTED) and the merge runs again.
  ASSIGN_OR_RETURN(const MapInfo info, store_->GetMap(map_id));
  ASSIGN_OR_RETURN(std::vector<TextObservation> observations,
                   ListAll<TextObservation>([&](const PageRequest& page) {
                     return store_->ListTextObservations(map_id, page);
                   }));
  std::vector<text::TextObservation> reads;
  reads.reserve(observations.size());
  for (const TextObservation& o : observations) {
    reads.push_back({o.text, o.position_m, o.confidence});
  }
  ASSIGN_OR_RETURN(std::vector<text::TextLandmark> merged,
                   text::MergeObservations(reads, options_.merge));
  std::vector<TextLandmark> landmarks;
  for (text::TextLandmark& m : merged) {
    LandmarkExtras extras;
    for (int& index : m.observation_ids) {  // batch indices → observation ids
      const TextObservation& o = observations[index];
      extras.normal_sum += o.confidence * o.normal;
      extras.first_seen = std::min(extras.first_seen, o.observe_time);
      extras.last_seen = std::max(extras.last_seen, o.observe_time);
      index = static_cast<int>(o.id);
    }
    landmarks.push_back(ToLandmark(m, extras));
  }
  RETURN_IF_ERROR(
      store_->ReplaceTextLandmarks(map_id, landmarks, clock_(), info.landmark_revision));
  return landmarks;
}

absl::StatusOr<std::vector<PlaceResult>> SemanticMap::SearchPlaces(absl::string_view map_id,
                                                                   absl::string_view query,
                                                                   int max_results) {
  RETURN_IF_ERROR(ValidateMapId(map_id));
  if (absl::StripAsciiWhitespace(query).empty()) {
    return absl::InvalidArgumentError("query: empty");
  }
  if (query.size() > 256) return absl::InvalidArgumentError("query: longer than 256 bytes");
  if (max_results < 0) return absl::InvalidArgumentError("max_results: negative");
  if (max_results == 0) max_results = options_.default_search_results;
  max_results = std::min(max_results, options_.max_search_results);

  std::shared_ptr<const SearchSnapshot> snapshot;
  {
    std::shared_ptr<MapState> state = State(map_id);
    absl::MutexLock lock(&state->mu);
    RETURN_IF_ERROR(EnsureCurrent(map_id, state.get()));
    if (state->search == nullptr) {
      std::vector<TextLandmark> landmarks;
      std::vector<std::string> texts;
      for (const text::TextLandmark& m : state->merger->landmarks()) {
        landmarks.push_back(ToLandmark(m, state->extras[m.observation_ids.front()]));
        texts.push_back(m.text);
      }
      state->search = std::make_shared<const SearchSnapshot>(
          SearchSnapshot{std::move(landmarks), text::PlaceIndex(texts, options_.search)});
    }
    snapshot = state->search;
  }
  std::vector<PlaceResult> results;
  for (const text::PlaceMatch& match :
       snapshot->index.Rank(std::string_view(query.data(), query.size()), max_results)) {
    if (match.score <= 0) break;
    results.push_back({snapshot->landmarks[match.index], match.score, match.normalized_score});
  }
  return results;
}

absl::StatusOr<BatchWriteResult> SemanticMap::AddKeyframes(absl::string_view map_id,
                                                           absl::string_view request_id,
                                                           std::vector<Keyframe> keyframes) {
  RETURN_IF_ERROR(ValidateMapId(map_id));
  RETURN_IF_ERROR(ValidateRequestId(request_id));
  RETURN_IF_ERROR(ValidateKeyframes(&keyframes, options_.max_batch_size));
  Fingerprint fingerprint;
  for (const Keyframe& k : keyframes) {
    fingerprint.Add(k.id);
    fingerprint.Add(k.stamp);
    fingerprint.Add(k.pose);
    for (const auto& [word, weight] : k.bow_vector) {
      fingerprint.Add(uint64_t{word});
      fingerprint.Add(weight);
    }
    fingerprint.Add(k.scene_label);
    fingerprint.Add(k.scene_activity);
    // Only when set, so fingerprints of feature-less batches recorded before
    // features existed still match a replay.
    if (!k.features.empty()) fingerprint.Add(PackKeyframeFeatures(k.features));
    if (!k.camera_id.empty()) fingerprint.Add(absl::string_view("camera_id:" + k.camera_id));
    if (k.camera.known()) fingerprint.Add(absl::string_view("camera:" + PackKeyframeCamera(k.camera)));
  }
  return store_->AddKeyframes(map_id, {std::string(request_id), fingerprint.value()}, keyframes,
                              clock_());
}

absl::StatusOr<Page<Keyframe>> SemanticMap::ListKeyframes(absl::string_view map_id,
                                                          PageRequest page) {
  RETURN_IF_ERROR(ValidateMapId(map_id));
  // Keyframes with features are large (~60 kB with 1,000 keypoints): pages
  // hold at most kMaxKeyframePageSize of them.
  page = NormalizePage(std::move(page));
  page.page_size = std::min(page.page_size, kMaxKeyframePageSize);
  return store_->ListKeyframes(map_id, page);
}

std::string SemanticMap::KeyframePageTokenAfter(absl::string_view map_id, int64_t keyframe_id) {
  // The stores' keyframe scope (sqlite/postgres ListKeyframes).
  return EncodePageToken(absl::StrCat("keyframes/", map_id), keyframe_id);
}

absl::StatusOr<BatchWriteResult> SemanticMap::AddMapPoints(absl::string_view map_id,
                                                           absl::string_view request_id,
                                                           std::vector<MapPoint> points) {
  RETURN_IF_ERROR(ValidateMapId(map_id));
  RETURN_IF_ERROR(ValidateRequestId(request_id));
  RETURN_IF_ERROR(ValidateMapPoints(points, options_.max_batch_size));
  Fingerprint fingerprint;
  for (const MapPoint& p : points) {
    fingerprint.Add(p.id);
    fingerprint.Add(p.position_m);
    for (const int64_t k : p.keyframe_ids) fingerprint.Add(k);
    // Only when set, so a retry of a batch stored before descriptors
    // existed still matches its fingerprint.
    if (!p.descriptor.empty()) fingerprint.Add(absl::string_view(p.descriptor));
  }
  return store_->AddMapPoints(map_id, {std::string(request_id), fingerprint.value()}, points,
                              clock_());
}

absl::StatusOr<Page<MapPoint>> SemanticMap::ListMapPoints(absl::string_view map_id,
                                                          PageRequest page) {
  RETURN_IF_ERROR(ValidateMapId(map_id));
  return store_->ListMapPoints(map_id, NormalizePage(std::move(page)));
}

absl::StatusOr<OccupancyGrid> SemanticMap::PutOccupancyGrid(absl::string_view map_id,
                                                            const OccupancyGrid& grid) {
  RETURN_IF_ERROR(ValidateMapId(map_id));
  RETURN_IF_ERROR(ValidateOccupancyGrid(grid, options_.max_grid_cells));
  return store_->PutOccupancyGrid(map_id, grid, clock_());
}

absl::StatusOr<OccupancyGrid> SemanticMap::GetOccupancyGrid(absl::string_view map_id,
                                                            int64_t version) {
  RETURN_IF_ERROR(ValidateMapId(map_id));
  if (version < 0) return absl::InvalidArgumentError("version: negative");
  return store_->GetOccupancyGrid(map_id, version);
}

absl::StatusOr<TopologicalGraph> SemanticMap::GetTopologicalGraph(absl::string_view map_id) {
  RETURN_IF_ERROR(ValidateMapId(map_id));
  return store_->GetTopologicalGraph(map_id);
}

absl::StatusOr<TopologicalGraph> SemanticMap::BuildTopologicalGraph(absl::string_view map_id) {
  RETURN_IF_ERROR(ValidateMapId(map_id));
  ASSIGN_OR_RETURN(std::vector<Keyframe> keyframes, ListAll<Keyframe>([&](const PageRequest& page) {
                     return store_->ListKeyframes(map_id, page);
                   }));
  if (keyframes.size() < 2) {
    return absl::FailedPreconditionError(
        absl::StrCat("map '", map_id, "' has ", keyframes.size(), " keyframes; need at least 2"));
  }
  std::stable_sort(keyframes.begin(), keyframes.end(),
                   [](const Keyframe& a, const Keyframe& b) { return a.stamp < b.stamp; });
  std::vector<TrajectoryPoint> trajectory;
  for (const Keyframe& k : keyframes) {
    trajectory.push_back({k.id, k.pose.position_m.head<2>()});
  }
  ASSIGN_OR_RETURN(std::vector<TextLandmark> landmarks,
                   ListAll<TextLandmark>([&](const PageRequest& page) {
                     return store_->ListTextLandmarks(map_id, page);
                   }));
  std::vector<DoorSighting> doors;
  for (const TextLandmark& l : landmarks) {
    if (l.kind == LandmarkKind::kRoomNumber || l.kind == LandmarkKind::kName) {
      doors.push_back({l.id, l.position_m.head<2>(), l.text});
    }
  }
  ASSIGN_OR_RETURN(TopologicalGraph graph,
                   semantic_map::BuildTopologicalGraph(trajectory, doors, options_.topology));
  graph.build_time = clock_();
  RETURN_IF_ERROR(store_->ReplaceTopologicalGraph(map_id, graph, graph.build_time));
  return graph;
}

}  // namespace signmap::semantic_map
