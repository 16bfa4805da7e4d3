// Absolute and relative pose errors (APE = ATE for the translation part, and
// RPE) with evo's definitions, options, statistics and titles, so that a
// number printed by signmap can be checked against `evo_ape` / `evo_rpe`.
//
// Definitions (ref poses Q, estimated poses P, both T_world_sensor):
//  * APE_i: E_i = Q_i⁻¹·P_i after association and alignment (alignment.h).
//    Translation part: |p_est,i - p_ref,i| [m] (= |trans(E_i)|; this is the
//    TUM benchmark's ATE when aligned with kSe3 / kSim3).
//  * RPE_ij: E_ij = (Q_i⁻¹·Q_j)⁻¹·(P_i⁻¹·P_j) for the pairs (i, j) chosen by
//    the delta (below). Translation part |trans(E_ij)| [m].
//  * Pose relations on E: translation part [m]; rotation angle |log(rot E)|
//    [deg] or [rad]; rotation part ‖rot(E) - I‖_F (chordal, unit-less);
//    full transformation ‖E - I‖_F (unit-less).
//  * Pairs for RPE (evo's filters), computed on the estimate's poses by
//    default as evo does (on the reference with pairs_from_reference):
//    - kFrames, consecutive: ids 0, Δ, 2Δ, … and pairs (ids[k], ids[k+1]);
//      all pairs: (i, i + Δ) for every i.
//    - kMeters, consecutive: walking along the path, an id is emitted each
//      time the distance travelled since the previous id (or since the first
//      pose, which is itself not an id) reaches Δ; pairs of consecutive ids.
//      All pairs: for every i, the j > i whose path length from i is closest
//      to Δ, kept when within rel_delta_tol·Δ.
//  * Statistics as numpy: rmse = sqrt(mean e²), mean, median (mean of the two
//    middle values for an even count), std (population, ddof = 0), min,
//    max, sse = Σ e².
//
// All functions are thread-compatible and return absl::Status errors.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "libs/trajectory_eval/alignment.h"
#include "libs/trajectory_eval/association.h"
#include "libs/trajectory_eval/trajectory.h"

namespace signmap::trajectory_eval {

// What part of the error pose E is measured.
enum class PoseRelation {
  kTranslation,       // [m]
  kRotationAngleDeg,  // [deg]
  kRotationAngleRad,  // [rad]
  kRotationPart,      // ‖R - I‖_F, unit-less
  kFull,              // ‖E - I‖_F, unit-less
};

// "trans_part" / "angle_deg" / "angle_rad" / "rot_part" / "full" (evo's -r
// names; "translation" is accepted too) → relation; INVALID_ARGUMENT otherwise.
absl::StatusOr<PoseRelation> ParsePoseRelation(const std::string& name);

// evo's wording, e.g. "translation part (m)", "rotation angle in degrees (deg)".
std::string PoseRelationTitle(PoseRelation relation);

// Summary of an error vector, named and computed as evo does (file comment).
struct Statistics {
  size_t count = 0;
  double rmse = 0;
  double mean = 0;
  double median = 0;
  double std = 0;
  double min = 0;
  double max = 0;
  double sse = 0;
};

// Statistics of `errors`; INVALID_ARGUMENT when empty or not finite.
absl::StatusOr<Statistics> ComputeStatistics(const std::vector<double>& errors);

// evo's printout: the title, a blank line, then "       max\t1.234567" lines
// for max, mean, median, min, rmse, sse, std (evo's sorted order, 6 decimals).
std::string FormatStatistics(const std::string& title, const Statistics& stats);

struct ApeOptions {
  AssociationOptions association;
  AlignmentOptions alignment;
  PoseRelation relation = PoseRelation::kTranslation;
};

struct ApeResult {
  std::string title;           // evo's, e.g. "APE w.r.t. translation part (m)\n(not aligned)"
  std::vector<double> errors;  // one per associated pair
  Statistics stats;
  Similarity3 alignment;          // what was applied to the estimate
  AssociatedTrajectories synced;  // associated ref and ALIGNED estimate
};

// APE of `est` against `ref`: associate (association.h), align
// (alignment.h), then compare pose by pose. Errors from those steps are
// passed on; INVALID_ARGUMENT for bad options.
absl::StatusOr<ApeResult> ComputeApe(const Trajectory& ref, const Trajectory& est,
                                     const ApeOptions& options = {});

enum class DeltaUnit { kFrames, kMeters };

struct RpeOptions {
  AssociationOptions association;
  // RPE is invariant to a rigid alignment; a scale correction (kSim3,
  // kScaleOnly) does change it. Default none, as evo_rpe.
  AlignmentOptions alignment;
  PoseRelation relation = PoseRelation::kTranslation;
  // Pair spacing in `delta_unit`; for kFrames a positive integer. evo's
  // default is 1 frame.
  double delta = 1.0;
  DeltaUnit delta_unit = DeltaUnit::kFrames;
  // Accepted |path length - delta| as a fraction of delta (all-pairs kMeters).
  double rel_delta_tol = 0.1;
  bool all_pairs = false;
  // Choose the pairs on the reference instead of the estimate
  // (evo --pairs_from_reference; evo's default is the estimate).
  bool pairs_from_reference = false;

  // INVALID_ARGUMENT for delta <= 0 (or non-integer frames), rel_delta_tol < 0.
  absl::Status Validate() const;
};

struct RpeResult {
  std::string title;           // e.g. "RPE w.r.t. translation part (m)\nfor delta = 10.0 (m) using
                               // consecutive pairs\n(not aligned)"
  std::vector<double> errors;  // one per pair
  std::vector<std::pair<size_t, size_t>> id_pairs;  // indices into the associated trajectories
  Statistics stats;
  Similarity3 alignment;
  AssociatedTrajectories synced;  // associated ref and aligned estimate
};

// The RPE index pairs of `poses` (see the file comment). An empty result is
// FAILED_PRECONDITION ("delta = ... produced an empty index list").
absl::StatusOr<std::vector<std::pair<size_t, size_t>>> RpePairs(const Trajectory& poses,
                                                                const RpeOptions& options);

// RPE of `est` against `ref` after association and (optional) alignment.
absl::StatusOr<RpeResult> ComputeRpe(const Trajectory& ref, const Trajectory& est,
                                     const RpeOptions& options = {});

}  // namespace signmap::trajectory_eval
