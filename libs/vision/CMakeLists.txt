# signmap::vision       ORB extraction (G-ORB / I-ORB) and matching with paper 002's
#                       constraints; OpenCV features2d only.
# signmap::vision_eval  matching-accuracy evaluation against depth + poses (TUM
#                       RGB-D, simulator); adds the data-set readers and the renderer.
signmap_cc_library(
  NAME vision
  HDRS orb_extractor.h matcher.h test_images.h
  SRCS orb_extractor.cc matcher.cc
  DEPS absl::status absl::statusor absl::strings opencv_core opencv_imgproc opencv_features2d
)

signmap_cc_library(
  NAME vision_eval
  HDRS matching_eval.h
  SRCS matching_eval.cc
  DEPS signmap::vision signmap::common signmap::datasets signmap::sim absl::str_format
       Eigen3::Eigen opencv_calib3d
)

signmap_cc_test(
  NAME vision_test
  SRCS orb_extractor_test.cc matcher_test.cc matching_eval_test.cc
  DEPS signmap::vision signmap::vision_eval opencv_imgcodecs
  LABELS vision
)

signmap_cc_binary(
  NAME vision_bench
  SRCS vision_bench.cc
  DEPS signmap::vision signmap::vision_eval absl::str_format
)
