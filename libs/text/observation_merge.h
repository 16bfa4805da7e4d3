// Merging of text observations placed on the map into text landmarks
// (paper 001 §IV-C; DESIGN.md "Semantic map").
//
// Each OCR read of a sign becomes a TextObservation at a 3D point in the map
// frame. Reads closer than `radius_m` (paper: r = 50 cm) whose best
// semi-global alignment scores at least `min_score` (paper: 4) are merged with
// MergeStrings() (alignment.h), and merging repeats until no pair qualifies.
// The result is one TextLandmark per sign, with the merged text, the
// confidence-weighted mean position and the ids of the reads it came from.
//
// Two entry points:
//  * MergeObservations(): full re-merge of a batch, deterministic — at every
//    step the qualifying pair with the highest score merges (ties: the pair
//    of oldest landmarks), which makes the result independent of hash or
//    thread order and reproducible across runs;
//  * TextLandmarkMerger: incremental, one observation at a time, for the
//    map-service while a robot is mapping. Greedy and order dependent: it may
//    differ from a full re-merge of the same reads, so the map-service should
//    run MergeObservations() again when a mapping session is finalised.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/text/alignment.h"

namespace signmap::text {

// One OCR read placed on the map.
struct TextObservation {
  std::string text;  // UTF-8 as recognised; empty reads are ignored by the batch merge
  Eigen::Vector3d position_map_m = Eigen::Vector3d::Zero();  // map frame [m], finite
  double confidence = 1.0;                                   // recogniser confidence in [0, 1]
};

// A merged sign.
struct TextLandmark {
  std::string text;  // merged UTF-8 text
  // Confidence-weighted mean of the member positions, map frame [m]; the
  // unweighted mean when every member has confidence 0.
  Eigen::Vector3d position_map_m = Eigen::Vector3d::Zero();
  double confidence_sum = 0.0;  // Σ member confidences
  int observation_count = 0;    // == observation_ids.size()
  // Ids of the member observations, ascending: indices into the batch for
  // MergeObservations(), caller-chosen ids for TextLandmarkMerger::Add().
  std::vector<int> observation_ids;

  // Mean member confidence in [0, 1] (0 for an empty landmark).
  double MeanConfidence() const {
    return observation_count > 0 ? confidence_sum / observation_count : 0.0;
  }
};

struct ObservationMergeOptions {
  // Scores of the alignment; the default is the paper's text (free end gaps).
  AlignmentOptions alignment;
  // Two landmarks are neighbours when their positions are at most this far
  // apart (Euclidean, 3D) [m]. Paper 001: r = 50 cm. Must be finite and ≥ 0.
  double radius_m = 0.5;
  // Merge when the best alignment score is at least this. Paper 001: "above a
  // threshold (in practice, 4 works well)" — 4 is two matched characters
  // with free end gaps, so short reads merge easily; raise it for maps with
  // many short labels close together.
  int min_score = 4;

  // OK, or INVALID_ARGUMENT naming the first field out of range.
  absl::Status Validate() const;
};

// Full re-merge of `observations`. Returns the landmarks ordered by their
// smallest observation id. Every non-empty observation appears in exactly one
// landmark; observations whose text is empty are skipped (they carry no
// information to merge or search).
//
// Algorithm: start with one landmark per observation; while some pair of
// landmarks within radius_m scores ≥ min_score, merge the best pair (highest
// score; ties: lowest creation order). The text is MergeStrings(x, y), x
// being the landmark with the larger confidence_sum (then more observations,
// then older), so mismatch ties favour the better-supported read. Distances
// use the landmarks' current (mean) positions.
// Complexity: O(N²) distance checks plus one alignment per neighbouring pair
// initially and per neighbour of each new landmark; pair scores are cached.
// Errors: INVALID_ARGUMENT for invalid options, a non-finite position or a
// confidence outside [0, 1] (the message names the observation index).
// Thread safety: pure.
absl::StatusOr<std::vector<TextLandmark>> MergeObservations(
    const std::vector<TextObservation>& observations, const ObservationMergeOptions& options = {});

// Incremental merging. Thread-compatible: const methods may run concurrently,
// Add() needs exclusive access (the owner, e.g. the map-service's map object,
// holds the lock).
class TextLandmarkMerger {
 public:
  // Errors: INVALID_ARGUMENT for invalid options.
  static absl::StatusOr<TextLandmarkMerger> Create(const ObservationMergeOptions& options,
                                                   std::vector<TextLandmark> landmarks = {});

  // Adds one observation with a caller-chosen id (e.g. its database row).
  // The observation merges into the best-scoring landmark within radius_m
  // (score ≥ min_score; ties: lowest index), or starts a new landmark. A
  // merged landmark may now qualify with another one; such cascades are
  // followed until no merge applies, removing absorbed landmarks (indices of
  // later landmarks shift down). Returns the index, after the call, of the
  // landmark that contains the observation.
  // Complexity: O(L) distance checks plus alignments with the neighbours.
  // Errors: INVALID_ARGUMENT for empty text, a non-finite position or a
  // confidence outside [0, 1]; the merger is unchanged then.
  absl::StatusOr<int> Add(const TextObservation& observation, int observation_id);

  const std::vector<TextLandmark>& landmarks() const { return landmarks_; }
  const ObservationMergeOptions& options() const { return options_; }

 private:
  TextLandmarkMerger(const ObservationMergeOptions& options, std::vector<TextLandmark> landmarks)
      : options_(options), landmarks_(std::move(landmarks)) {}

  ObservationMergeOptions options_;
  std::vector<TextLandmark> landmarks_;
};

// Combines two landmarks: text per MergeStrings() (the better-supported one
// first, as in MergeObservations), weighted mean position, summed confidence,
// united ids. Exposed for the map-service, which merges stored landmarks.
TextLandmark CombineLandmarks(const TextLandmark& x, const TextLandmark& y,
                              const AlignmentOptions& options);

}  // namespace signmap::text
