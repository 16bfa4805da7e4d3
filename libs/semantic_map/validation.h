// Validation of request data for the semantic map.
//
// Every check returns INVALID_ARGUMENT with a message that starts with the
// offending field's path in the API's own names, so a client can find it:
//   "observations[3].position.x_m: not finite"
//   "observations[0].confidence: must be in [0, 1], got 1.5"
//   "observations: 10001 items exceed the limit of 10000"
// Validators that take a pointer also canonicalise what they accept: unit
// normals and quaternions, sorted bag-of-words vectors.
//
// Thread safety: pure functions.
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "libs/semantic_map/map_types.h"

namespace signmap::semantic_map {

// Map ids follow AIP-122: [a-z][a-z0-9-]{0,62}, not ending in '-'.
absl::Status ValidateMapId(absl::string_view map_id, absl::string_view field = "map_id");

// Request ids (AIP-155): at most 128 printable ASCII characters; empty = none.
absl::Status ValidateRequestId(absl::string_view request_id);

// Non-empty batches of at most max_batch_size items; each observation has
// non-empty text (≤ 1,000 bytes), confidence in [0, 1], finite positions,
// a finite camera pose with a non-zero quaternion, a finite normal and a
// source_keyframe_id ≥ 0. Normals and quaternions are normalised.
absl::Status ValidateTextObservations(std::vector<TextObservation>* observations,
                                      int max_batch_size);

// Keyframes: ids > 0 and unique in the batch, finite poses, bag-of-words
// weights finite and ≥ 0 with unique word ids (sorted here), scene_activity
// in [0, 1], camera_id ≤ 256 bytes, at most kMaxKeyframeFeatures features
// each with finite pixels within ±1e6 px, octave in [0, 31], size ≥ 0,
// angle in [0, 360) or -1, a kKeyframeDescriptorBytes descriptor and
// map_point_id ≥ 0 ("keyframes[2].features[7].feature_descriptor: 31 bytes;
// …").
absl::Status ValidateKeyframes(std::vector<Keyframe>* keyframes, int max_batch_size);

// Map points: ids > 0 and unique in the batch, finite positions, a
// descriptor of 0 or kMapPointDescriptorBytes bytes.
absl::Status ValidateMapPoints(const std::vector<MapPoint>& points, int max_batch_size);

// Grids: width, height > 0 with width × height ≤ max_cells and equal to the
// number of cells; resolution finite and > 0; finite origin; cells in
// [-1, 100].
absl::Status ValidateOccupancyGrid(const OccupancyGrid& grid, int64_t max_cells);

}  // namespace signmap::semantic_map
