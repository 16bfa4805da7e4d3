# signmap::ocr — text detection and recognition engines behind the
# TextDetector / TextRecognizer interfaces (DESIGN.md "Text detection",
# "Text recognition"): the PP-OCRv4 DB detector and CTC recognizer on OpenCV
# dnn, quad rectification, model-folder resolution. No gRPC here.
#
# The models are not in the tree: scripts/setup.sh runs
# tools/ocr_models/fetch_models.sh, which caches converted models in
# $SIGNMAP_MODEL_DIR (default ~/.cache/signmap/models).

# The top-level find_package(OpenCV) does not list dnn; ask for it here.
find_package(OpenCV REQUIRED COMPONENTS core imgproc dnn freetype)

signmap_cc_library(
  NAME ocr
  SRCS rectify.cc model_paths.cc db_detector.cc ppocr_recognizer.cc
  HDRS text_types.h text_detector.h text_recognizer.h rectify.h model_paths.h db_detector.h
       ppocr_recognizer.h
  DEPS signmap::common absl::status absl::statusor absl::strings absl::synchronization
       opencv_core opencv_imgproc opencv_dnn
)

# Model-free tests: rectification, model paths and errors, DB post-processing
# and CTC decoding on synthetic inputs.
signmap_cc_test(
  NAME ocr_unit_test
  SRCS rectify_test.cc model_paths_test.cc db_postprocess_test.cc ctc_decode_test.cc
  DEPS signmap::ocr opencv_imgproc
  LABELS unit
)

# The real networks on rendered doorplates. Needs the converted models and
# FAILS (with a hint to run scripts/setup.sh) when they are absent, because
# CI runs scripts/setup.sh first.
signmap_cc_test(
  NAME ocr_dnn_test
  SRCS ocr_dnn_test.cc ocr_test_util.cc
  DEPS signmap::ocr opencv_imgproc opencv_freetype
  LABELS models
  TIMEOUT 600
)

# Per-call timings on one core: DB detection at several input sizes and
# recognition per crop width.
signmap_cc_binary(
  NAME ocr_dnn_bench
  SRCS ocr_dnn_bench.cc ocr_test_util.cc
  DEPS signmap::ocr opencv_imgproc opencv_freetype benchmark::benchmark
)
