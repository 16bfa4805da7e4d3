# signmap::slam_eval_matching  paper 002 Table 3 report (G-ORB vs I-ORB), shared with
#                              tools/vision_eval (signmap-eval-matching).
# signmap::slam_eval_carmen    CARMEN grids + LaserSlam2D RMSE, shared with tools/laser_maps.
# signmap::slam_eval           `signmap eval slam` (issue 5 "Evaluation"): the above, corridor
#                              place classes against the simulator's truth and BoW place
#                              recognition, ATE against evo's results (evo_report.h),
#                              into one Markdown report.
signmap_cc_library(
  NAME slam_eval_matching
  HDRS matching_report.h
  SRCS matching_report.cc
  DEPS signmap::vision_eval signmap::common absl::status absl::statusor absl::strings
       absl::str_format
)

signmap_cc_library(
  NAME slam_eval_carmen
  HDRS carmen_report.h
  SRCS carmen_report.cc
  DEPS signmap::laser signmap::datasets signmap::common absl::status absl::statusor
       absl::strings absl::str_format opencv_core opencv_imgcodecs
)

# signmap::slam_eval_vo  part vo: libs/vslam on the simulator drives and TUM fr1_rpy.
signmap_cc_library(
  NAME slam_eval_vo
  HDRS vo_report.h
  SRCS vo_report.cc
  DEPS signmap::vslam_eval signmap::vision absl::status absl::statusor absl::strings
       absl::str_format
)

signmap_cc_library(
  NAME slam_eval
  HDRS slam_eval.h evo_report.h
  SRCS slam_eval.cc slam_eval_sim.cc evo_report.cc
  DEPS signmap::slam_eval_matching signmap::slam_eval_carmen signmap::slam_eval_vo signmap::laser
       signmap::trajectory_eval
       signmap::laser_test_util signmap::bow signmap::bow_sim signmap::sim absl::status
       absl::statusor absl::strings absl::str_format opencv_core
)

target_compile_definitions(signmap_slam_eval PRIVATE
  SIGNMAP_SLAM_EVAL_DEFAULT_DATA_DIR="${SIGNMAP_SHARED_DATA_DIR}")

# `--quick` end to end (1 gap, 10 + 10 matching pairs, ACES only, 2 tours, k=8 L=3
# vocabulary; TUM / CARMEN skipped when ../shared/data is absent) against bounds from
# truth: ~18 s CPU.
signmap_cc_test(
  NAME eval_slam_test
  SRCS slam_eval_test.cc
  DEPS signmap::slam_eval
  LABELS eval slam
  TIMEOUT 300
)

# Part vo --quick (hotel5 10 m and 150 TUM frames, I-ORB, rotation-aware off / on)
# against the simulator's truth and the TUM ground truth.
signmap_cc_test(
  NAME vo_report_test
  SRCS vo_report_test.cc
  DEPS signmap::slam_eval_vo
  LABELS eval slam
  TIMEOUT 300
)

# signmap-eval-slam: the same as `signmap eval slam` without the rest of the CLI.
signmap_cc_binary(
  NAME slam_eval_main
  OUTPUT_NAME signmap-eval-slam
  SRCS slam_eval_main.cc
  DEPS signmap::slam_eval absl::strings
)
