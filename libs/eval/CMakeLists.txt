# signmap::eval — the evaluations that reproduce the papers' tables
# (DESIGN.md "Evaluation"): door-area frame generation from the simulator,
# detection / recognition metrics, the tesseract CLI baseline and the
# `signmap eval ocr` report (issue 3).
signmap_cc_library(
  NAME eval
  SRCS door_frames.cc eval_metrics.cc tesseract_cli.cc ocr_eval.cc
  HDRS door_frames.h eval_metrics.h tesseract_cli.h ocr_eval.h
  DEPS signmap::sim signmap::ocr signmap::ocr_tesseract signmap::ocr_pipeline signmap::text
       signmap::datasets absl::status absl::statusor absl::strings absl::str_format
       opencv_core opencv_imgproc opencv_imgcodecs
)
target_compile_definitions(signmap_eval PRIVATE
  SIGNMAP_EVAL_DEFAULT_DATA_DIR="${SIGNMAP_SHARED_DATA_DIR}")

# Frame generator, metrics and a 6-frame end-to-end report. The end-to-end
# case needs the PP-OCR models (scripts/setup.sh) like ocr_dnn_test.
signmap_cc_test(
  NAME eval_ocr_test
  SRCS eval_ocr_test.cc
  DEPS signmap::eval
  LABELS models eval
  ENV OMP_THREAD_LIMIT=1
  TIMEOUT 900
)
