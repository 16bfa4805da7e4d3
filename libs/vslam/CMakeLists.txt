# signmap::vslam       monocular visual SLAM front end (paper 000 §3.2, paper 002
#                      §2.2): camera model, frames, map, two-view initializer,
#                      tracking, keyframes, local mapping. Pure library.
# signmap::vslam_eval  simulator / TUM evaluation of the tracker (ATE, losses).
signmap_cc_library(
  NAME vslam
  HDRS camera.h frame.h map.h matching.h triangulation.h initializer.h pose_optimizer.h
       keyframe_policy.h local_ba.h local_mapping.h tracker.h motion_model.h keyframe_bow.h relocalizer.h map_io.h
       loop_closing.h scale_window.h
  SRCS camera.cc frame.cc map.cc matching.cc triangulation.cc initializer.cc pose_optimizer.cc
       keyframe_policy.cc local_ba.cc local_mapping.cc tracker.cc motion_model.cc keyframe_bow.cc relocalizer.cc
       map_io.cc tracker_bow.cc scale_window.cc
       loop_closing.cc loop_correction.cc
  DEPS signmap::vision signmap::common signmap::bow absl::status absl::statusor absl::strings
       absl::str_format Eigen3::Eigen opencv_core opencv_calib3d
)
# Local BA, global BA and the loop's pose graph run on libs/optim (Ceres,
# required; libs/optim is configured before libs/vslam).
target_link_libraries(signmap_vslam PUBLIC signmap::optim)
# The deferred scale window's worker thread (scale_window.h).
target_link_libraries(signmap_vslam PUBLIC Threads::Threads)
# SimVocabularyPath() (keyframe_bow.cc, vocabulary_lookup.h) falls back to the
# source tree it was compiled from when SIGNMAP_SOURCE_DIR is unset.
set_property(SOURCE keyframe_bow.cc APPEND PROPERTY COMPILE_DEFINITIONS
             SIGNMAP_VSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

signmap_cc_library(
  NAME vslam_sim
  HDRS sim_drive.h
  SRCS sim_drive.cc
  DEPS signmap::vslam signmap::sim opencv_imgproc
)

signmap_cc_library(
  NAME vslam_eval
  HDRS evaluation.h tum_evaluation.h
  SRCS evaluation.cc tum_evaluation.cc
  DEPS signmap::vslam signmap::vslam_sim signmap::trajectory_eval signmap::vision_eval
       signmap::datasets absl::str_format opencv_imgproc
)

signmap_cc_test(
  NAME vslam_test
  SRCS initializer_test.cc tracker_test.cc
  DEPS signmap::vslam signmap::vslam_sim signmap::vslam_eval
  LABELS vslam
)

# The odometry-free mode (motion_model.h) against the simulator's truth.
signmap_cc_test(
  NAME vslam_visual_only_test
  SRCS motion_model_test.cc
  DEPS signmap::vslam signmap::vslam_eval
  LABELS vslam
)

# Wheel odometry in the tracker (per-frame prior, odometry edges, weak
# tracking) on the `loop` world's truth.
signmap_cc_test(
  NAME vslam_tracker_odometry_test
  SRCS tracker_odometry_test.cc
  DEPS signmap::vslam signmap::vslam_eval
  LABELS vslam
)

# The scale window of local mapping (wheel-odometry scale) on office's truth.
signmap_cc_test(
  NAME vslam_scale_window_test
  SRCS scale_window_test.cc
  DEPS signmap::vslam signmap::vslam_eval
  LABELS vslam
)

# Loop closing (loop_closing.h) on the `loop` and hotel5 worlds, simulator truth.
signmap_cc_test(
  NAME vslam_loop_closing_test
  SRCS loop_closing_test.cc
  DEPS signmap::vslam signmap::vslam_sim signmap::trajectory_eval
  LABELS vslam
)

# Relocalization (kidnap) and localization-only mode on hotel5's truth;
# reads the committed vocabulary via SIGNMAP_SOURCE_DIR.
signmap_cc_test(
  NAME vslam_relocalization_test
  SRCS relocalization_test.cc
  DEPS signmap::vslam signmap::vslam_sim
  LABELS vslam
)

# The vocabulary lookup without SIGNMAP_SOURCE_DIR (vocabulary_lookup.h).
signmap_cc_test(
  NAME vslam_vocabulary_lookup_test
  SRCS vocabulary_lookup_test.cc
  DEPS signmap::vslam
  LABELS vslam
)

signmap_cc_binary(
  NAME vslam_bench
  SRCS vslam_bench.cc
  DEPS signmap::vslam signmap::vslam_sim benchmark::benchmark
)

# Relocalization success rate, pose error and time over random kidnaps.
signmap_cc_binary(
  NAME signmap-eval-reloc
  SRCS reloc_eval_main.cc
  DEPS signmap::vslam signmap::vslam_sim signmap::sim absl::strings opencv_imgproc
)

signmap_cc_binary(
  NAME signmap-eval-vslam
  SRCS eval_main.cc
  DEPS signmap::vslam_eval
)
