# signmap-train-textdet: trains the patch classifier of paper 001 (weights
# file libs/ocr/models/patch_lr_v1.txt), renders synthetic doorplate frames
# with ground truth, and compares the text detectors on a list of frames.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs freetype)

# The list-file reader and the synthetic frame renderer (also for benches).
signmap_cc_library(
  NAME textdet_dataset
  SRCS textdet_dataset.cc
  HDRS textdet_dataset.h
  DEPS absl::status absl::statusor absl::strings opencv_core opencv_imgproc opencv_freetype
)

signmap_cc_binary(
  NAME train_textdet
  OUTPUT_NAME signmap-train-textdet
  SRCS main.cc
  DEPS signmap::ocr signmap::textdet_dataset opencv_imgcodecs absl::strings
)
