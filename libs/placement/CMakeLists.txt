# signmap::placement — placing an OCR line on the wall: the camera ray meets
# the 2D laser scan (wall_placement.h). Shared by the semantic-map
# evaluation (libs/eval) and the demo robot client (clients/demo_robot); its
# tests are PlaceOnWallTest in eval_map_test (libs/eval/map_eval_test.cc).
signmap_cc_library(
  NAME placement
  SRCS wall_placement.cc
  HDRS wall_placement.h
  DEPS signmap::common absl::status absl::statusor absl::strings absl::str_format
       opencv_core opencv_calib3d
)
