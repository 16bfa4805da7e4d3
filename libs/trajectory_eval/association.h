// Time association of a reference and an estimated trajectory: which
// estimated pose is compared with which reference pose.
//
// Two methods:
//  * kEvoNearest (default) reproduces evo's sync.associate_trajectories
//    (evo 1.x): every pose of the SHORTER trajectory (the reference when both
//    are equally long) is matched to the nearest stamp of the longer one,
//    first index on ties (numpy argmin), and kept when |Δt| <= max_diff_s.
//    This is one-to-one whenever the shorter trajectory's stamps are spaced
//    by more than 2·max_diff_s (true for every published SLAM output at
//    <= 25 Hz against 0.02 s); otherwise one long pose may serve two short
//    ones, as in evo.
//  * kOneToOne reproduces TUM's associate.py: all pairs with
//    |Δt| < max_diff_s are sorted by |Δt| and taken greedily, each pose used
//    at most once; the result is sorted by reference stamp.
// Δt = stamp_ref - (stamp_est + offset_s) in both methods.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/trajectory_eval/trajectory.h"

namespace signmap::trajectory_eval {

enum class AssociationMethod { kEvoNearest, kOneToOne };

struct AssociationOptions {
  // Largest accepted |Δt| [s]. The project's convention (and TUM's RGB-D
  // benchmark at 30 Hz) is 0.02 s; evo's own default is 0.01 s, so pass 0.01
  // to reproduce an evo run made without --t_max_diff.
  double max_diff_s = 0.02;
  // Added to every estimated stamp before matching [s] (evo's --t_offset).
  double offset_s = 0.0;
  AssociationMethod method = AssociationMethod::kEvoNearest;

  // INVALID_ARGUMENT for a negative or non-finite max_diff_s or offset_s.
  absl::Status Validate() const;
};

// One matched pair: indices into the reference and the estimate.
struct IndexPair {
  size_t ref = 0;
  size_t est = 0;
};

// The matched index pairs, in the order described above. Both trajectories
// must carry stamps (INVALID_ARGUMENT otherwise); an empty result is not an
// error here (see Associate).
absl::StatusOr<std::vector<IndexPair>> MatchStamps(const Trajectory& ref, const Trajectory& est,
                                                   const AssociationOptions& options);

// Reference and estimate reduced to the matched pairs: entry i of `ref` and
// entry i of `est` are compared by the metrics.
struct AssociatedTrajectories {
  Trajectory ref;
  Trajectory est;
  std::vector<IndexPair> pairs;  // indices into the inputs
};

// Associates by time when both trajectories have stamps. When either has
// none (a KITTI path) the poses are paired by index and the sizes must be
// equal (evo's rule for paths); INVALID_ARGUMENT otherwise. FAILED_PRECONDITION
// when no stamp matches ("found no matching timestamps ...").
absl::StatusOr<AssociatedTrajectories> Associate(const Trajectory& ref, const Trajectory& est,
                                                 const AssociationOptions& options = {});

}  // namespace signmap::trajectory_eval
