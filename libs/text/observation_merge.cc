#include "libs/text/observation_merge.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <set>
#include <tuple>
#include <utility>

#include "absl/strings/str_cat.h"
#include "libs/common/status_macros.h"
#include "libs/text/unicode.h"

namespace signmap::text {
namespace {

absl::Status ValidateObservation(const TextObservation& o, const std::string& what) {
  if (!o.position_map_m.allFinite()) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": position_map_m is not finite"));
  }
  if (!(o.confidence >= 0.0 && o.confidence <= 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, ": confidence must be in [0, 1], got ", o.confidence));
  }
  return absl::OkStatus();
}

TextLandmark SingleLandmark(const TextObservation& o, int id) {
  TextLandmark landmark;
  landmark.text = o.text;
  landmark.position_map_m = o.position_map_m;
  landmark.confidence_sum = o.confidence;
  landmark.observation_count = 1;
  landmark.observation_ids = {id};
  return landmark;
}

// True when x should lead the merge (its characters win ties): more total
// confidence, then more reads, then the older (smaller first id) landmark.
bool LeadsMerge(const TextLandmark& x, const TextLandmark& y) {
  if (x.confidence_sum != y.confidence_sum) return x.confidence_sum > y.confidence_sum;
  if (x.observation_count != y.observation_count) {
    return x.observation_count > y.observation_count;
  }
  const int x_first = x.observation_ids.empty() ? 0 : x.observation_ids.front();
  const int y_first = y.observation_ids.empty() ? 0 : y.observation_ids.front();
  return x_first <= y_first;
}

bool WithinRadius(const TextLandmark& x, const TextLandmark& y, double radius_m) {
  return (x.position_map_m - y.position_map_m).squaredNorm() <= radius_m * radius_m;
}

}  // namespace

absl::Status ObservationMergeOptions::Validate() const {
  RETURN_IF_ERROR(alignment.Validate());
  if (!std::isfinite(radius_m) || radius_m < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("radius_m must be finite and >= 0, got ", radius_m));
  }
  return absl::OkStatus();
}

TextLandmark CombineLandmarks(const TextLandmark& x_in, const TextLandmark& y_in,
                              const AlignmentOptions& options) {
  const bool x_leads = LeadsMerge(x_in, y_in);
  const TextLandmark& x = x_leads ? x_in : y_in;
  const TextLandmark& y = x_leads ? y_in : x_in;
  TextLandmark out;
  out.text = MergeStrings(x.text, y.text, options).text;
  const double weight = x.confidence_sum + y.confidence_sum;
  if (weight > 0.0) {
    out.position_map_m =
        (x.confidence_sum * x.position_map_m + y.confidence_sum * y.position_map_m) / weight;
  } else {
    const int count = std::max(1, x.observation_count + y.observation_count);
    out.position_map_m =
        (x.observation_count * x.position_map_m + y.observation_count * y.position_map_m) / count;
  }
  out.confidence_sum = weight;
  out.observation_count = x.observation_count + y.observation_count;
  std::merge(x.observation_ids.begin(), x.observation_ids.end(), y.observation_ids.begin(),
             y.observation_ids.end(), std::back_inserter(out.observation_ids));
  return out;
}

absl::StatusOr<std::vector<TextLandmark>> MergeObservations(
    const std::vector<TextObservation>& observations, const ObservationMergeOptions& options) {
  RETURN_IF_ERROR(options.Validate());
  struct Node {
    TextLandmark landmark;
    std::u32string text;  // decoded once; alignments run on code points
    bool alive = true;
  };
  std::vector<Node> nodes;
  nodes.reserve(2 * observations.size());
  for (size_t i = 0; i < observations.size(); ++i) {
    const TextObservation& o = observations[i];
    RETURN_IF_ERROR(ValidateObservation(o, absl::StrCat("observation ", i)));
    if (o.text.empty()) continue;
    nodes.push_back({SingleLandmark(o, static_cast<int>(i)), DecodeUtf8(o.text), true});
  }

  // Qualifying pairs as (-score, lo, hi): the set's first element is the next
  // merge. Pairs involving a merged-away node are dropped lazily when popped.
  std::set<std::tuple<int, int, int>> candidates;
  auto consider = [&](int lo, int hi) {
    if (!WithinRadius(nodes[lo].landmark, nodes[hi].landmark, options.radius_m)) return;
    const int score = SemiGlobalScore(nodes[lo].text, nodes[hi].text, options.alignment);
    if (score >= options.min_score) candidates.emplace(-score, lo, hi);
  };
  for (int hi = 0; hi < static_cast<int>(nodes.size()); ++hi) {
    for (int lo = 0; lo < hi; ++lo) consider(lo, hi);
  }

  while (!candidates.empty()) {
    const auto [neg_score, lo, hi] = *candidates.begin();
    candidates.erase(candidates.begin());
    if (!nodes[lo].alive || !nodes[hi].alive) continue;
    nodes[lo].alive = false;
    nodes[hi].alive = false;
    TextLandmark merged =
        CombineLandmarks(nodes[lo].landmark, nodes[hi].landmark, options.alignment);
    std::u32string text = DecodeUtf8(merged.text);
    nodes.push_back({std::move(merged), std::move(text), true});
    const int created = static_cast<int>(nodes.size()) - 1;
    for (int other = 0; other < created; ++other) {
      if (nodes[other].alive) consider(other, created);
    }
  }

  std::vector<TextLandmark> landmarks;
  for (Node& node : nodes) {
    if (node.alive) landmarks.push_back(std::move(node.landmark));
  }
  std::sort(landmarks.begin(), landmarks.end(), [](const TextLandmark& x, const TextLandmark& y) {
    return x.observation_ids.front() < y.observation_ids.front();
  });
  return landmarks;
}

absl::StatusOr<TextLandmarkMerger> TextLandmarkMerger::Create(
    const ObservationMergeOptions& options, std::vector<TextLandmark> landmarks) {
  RETURN_IF_ERROR(options.Validate());
  return TextLandmarkMerger(options, std::move(landmarks));
}

absl::StatusOr<int> TextLandmarkMerger::Add(const TextObservation& observation,
                                            int observation_id) {
  RETURN_IF_ERROR(ValidateObservation(observation, absl::StrCat("observation ", observation_id)));
  if (observation.text.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("observation ", observation_id, ": text is empty"));
  }
  TextLandmark current = SingleLandmark(observation, observation_id);
  int index = -1;  // position of `current` in landmarks_, -1 while not stored
  while (true) {
    const std::u32string text = DecodeUtf8(current.text);
    int best = -1, best_score = 0;
    for (int k = 0; k < static_cast<int>(landmarks_.size()); ++k) {
      if (k == index || !WithinRadius(current, landmarks_[k], options_.radius_m)) continue;
      const int score = SemiGlobalScore(text, DecodeUtf8(landmarks_[k].text), options_.alignment);
      if (score >= options_.min_score && (best == -1 || score > best_score)) {
        best = k;
        best_score = score;
      }
    }
    if (best == -1) break;
    current = CombineLandmarks(current, landmarks_[best], options_.alignment);
    if (index == -1) {
      index = best;
    } else {
      // Keep the merged landmark at the lower index, drop the other one.
      const int keep = std::min(index, best), drop = std::max(index, best);
      landmarks_.erase(landmarks_.begin() + drop);
      index = keep;
    }
    landmarks_[index] = current;
  }
  if (index == -1) {
    landmarks_.push_back(std::move(current));
    index = static_cast<int>(landmarks_.size()) - 1;
  }
  return index;
}

}  // namespace signmap::text
