// Evaluation of the visual front end (used by `signmap eval slam` and the
// tests): run VisualOdometry over a simulator drive and compare with the
// simulator's ground truth.
//
// Figures: ATE (absolute trajectory error of the camera position, SE(3)
// Umeyama alignment — the scale is metric from odometry — and Sim(3) as for
// monocular SLAM; libs/trajectory_eval with evo's conventions) over the frames
// tracked OK; the same for the odometry-only camera trajectory as a baseline;
// tracking losses; keyframe and map-point counts (paper 002 Table 4); the
// fraction of map points within 0.10 m of a true surface; per-frame tracking
// time. The TUM RGB-D evaluation (no odometry) is in tum_evaluation.h.
#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "libs/trajectory_eval/metrics.h"
#include "libs/trajectory_eval/trajectory.h"
#include "libs/vslam/sim_drive.h"
#include "libs/vslam/tracker.h"

namespace signmap::vslam {

struct SimEvalOptions {
  SimDriveOptions drive;
  // intrinsics and T_base_camera are taken from the drive.
  VisualOdometryOptions vo;
  double max_distance_m = 20.0;  // stop after this much driving (truth); <= 0: whole tour
  int max_frames = 0;            // 0 = no limit
};

struct SlamEvalResult {
  int frames = 0;
  int ok_frames = 0;
  int lost_frames = 0;             // LOST after the first initialization
  int not_initialized_frames = 0;
  int resets = 0;
  int keyframes = 0;               // in the final map
  int keyframes_inserted = 0;      // over the run (maps are cleared on reset)
  int rotation_keyframes = 0;      // inserted by paper 002's rule
  int map_points = 0;              // in the final map
  double distance_m = 0.0;         // driven (truth)
  double ate_rmse_m = 0.0;         // frames tracked OK, aligned as ate_alignment
  std::string ate_alignment = "SE(3)";
  trajectory_eval::Statistics ate;
  double odometry_ate_rmse_m = 0.0;  // same frames, camera from odometry only
  // The final map's keyframes (after local BA and any loop correction, which
  // the per-frame estimates above never see), SE(3)-aligned, and the
  // odometry camera poses of the same frames. 0 with fewer than 3. [m]
  double keyframe_ate_rmse_m = 0.0;
  double keyframe_odometry_ate_rmse_m = 0.0;
  int keyframe_ate_count = 0;
  // Loop closing (options.vo.mapping.loop_closing): loops closed, and around
  // the first one the keyframe ATE (SE(3)) of the keyframes that existed
  // before it, with their poses before and after the correction, and of the
  // odometry at the same frames (-1 when no loop closed). [m]
  int loops_closed = 0;
  double loop_before_ate_m = -1, loop_after_ate_m = -1, loop_odometry_ate_m = -1;
  // Sim(3)-aligned ATE over the OK frames of ONE map (the one with most OK
  // frames: a visual-only map restarts with a new scale after a reset; with
  // odometry `map` is continuous and all OK frames count). [m]
  double sim3_ate_rmse_m = 0.0;
  int sim3_ate_frames = 0;         // frames in that ATE
  // "Sim(3)", or for collinear truth positions (Umeyama degenerate) "origin +
  // scale (collinear positions)": both relative to their first pose, then the
  // least-squares scale.
  std::string sim3_alignment = "Sim(3)";
  // The same ATE of a motionless estimate (RMS distance of the truth
  // positions from their mean): what Sim(3) alignment gives a trajectory
  // shrunk to a point; an estimate must beat it to carry information. [m]
  double sim3_static_rmse_m = 0.0;
  int first_ok_frame = -1;         // index of the first frame tracked OK (-1: never)
  std::vector<int> estimate_map;   // per estimate entry: resets before it (map number)
  double map_points_on_surface = 0.0;  // fraction within 0.10 m of a true surface
  std::vector<double> track_ms;        // wall time of each Track call [ms]
  std::vector<bool> keyframe_frame;    // per frame: a keyframe was inserted
  std::vector<std::string> lost_reasons;  // one per LOST frame
  // One line per frame (diagnostics, eval_main's --dump PREFIX_frames.txt):
  // "index stamp state tracked features keyframe ba_poses ba_rmse0_px
  // ba_rmse1_px ba_removed new_points culled sw_poses sw_rmse0_px sw_rmse1_px
  // sw_removed sw_iterations sw_ms reason" (sw: the scale window of
  // local_mapping.h, 0 when it did not run).
  std::vector<std::string> frame_log;
  trajectory_eval::Trajectory estimate, truth;  // OK frames, T_map_camera
  trajectory_eval::Trajectory odometry;         // OK frames, camera from odometry only
  // Final map keyframes (stamp of their frame): estimate, truth, odometry.
  trajectory_eval::Trajectory keyframe_estimate, keyframe_truth, keyframe_odometry;
};

absl::StatusOr<SlamEvalResult> EvaluateOnSimulator(const SimEvalOptions& options);

// Fills sim3_ate_rmse_m / sim3_ate_frames of `r` from r.estimate against
// `reference` (associated by stamp, evo's 0.02 s): all OK frames when
// `single_map` is false, else those of the map with most OK frames. Fewer
// than 3 associated frames leave the fields at 0.
absl::Status ComputeSim3Ate(const trajectory_eval::Trajectory& reference, bool single_map,
                            SlamEvalResult* r);

// One-paragraph summary of a result (for logs and the CLI).
std::string FormatSlamEval(const std::string& title, const SlamEvalResult& r);

}  // namespace signmap::vslam
