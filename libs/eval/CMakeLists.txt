# signmap::eval — the evaluations that reproduce the papers' tables
# (DESIGN.md "Evaluation"): door-area frame generation from the simulator,
# detection / recognition metrics, the tesseract CLI baseline and the
# `signmap eval ocr` report (issue 3).
signmap_cc_library(
  NAME eval
  SRCS door_frames.cc eval_metrics.cc tesseract_cli.cc ocr_eval.cc
       ocr_eval_common.cc ocr_eval_detection.cc ocr_eval_recognition.cc ocr_eval_frames.cc
       ocr_eval_latency.cc ocr_eval_real.cc ocr_eval_overlays.cc ocr_eval_report.cc ocr_eval_report_tables.cc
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

# `signmap eval map` (issue 4 "Evaluation"): paper 001's string- and user-level
# accuracy of the semantic map from simulator mapping runs through the real
# OCR (map_eval.h). Part of signmap::eval so that the CLI links it as is.
target_sources(signmap_eval PRIVATE
  map_eval.cc map_eval_metrics.cc map_eval_report.cc map_eval_run.cc
  map_eval.h map_eval_geometry.h map_eval_metrics.h map_eval_run.h)
target_link_libraries(signmap_eval PUBLIC signmap::semantic_map signmap::semantic_map_exports
                      signmap::laser signmap::placement opencv_calib3d)

# Placement geometry and scoring on synthetic input, then a short hotel5 run
# (first 15 m) through the real OCR: needs the PP-OCR models like ocr_dnn_test.
signmap_cc_test(
  NAME eval_map_test
  SRCS map_eval_test.cc
  DEPS signmap::eval
  LABELS eval models
  ENV OMP_THREAD_LIMIT=1
  TIMEOUT 600
)
