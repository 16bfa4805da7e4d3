# signmap-eval-matching: G-ORB vs I-ORB matching accuracy (paper 002 Table 3).
signmap_cc_binary(
  NAME vision_eval
  OUTPUT_NAME signmap-eval-matching
  SRCS main.cc
  DEPS signmap::slam_eval_matching signmap::common absl::strings absl::str_format
)
