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
  SRCS rectify.cc model_paths.cc db_detector.cc db_second_look.cc ppocr_recognizer.cc ctc_decode.cc
       detector_util.cc morph_detector.cc mser_detector.cc patch_features.cc patch_lr_model.cc
       patch_lr_detector.cc doorplate_detector.cc detector_registry.cc word_ink.cc
  HDRS text_types.h text_detector.h text_recognizer.h rectify.h model_paths.h db_detector.h
       ppocr_recognizer.h ctc_decode.h
       detector_util.h morph_detector.h mser_detector.h patch_features.h patch_lr_model.h
       patch_lr_detector.h doorplate_detector.h detector_registry.h word_ink.h
  DEPS signmap::common absl::status absl::statusor absl::strings absl::synchronization
       opencv_core opencv_imgproc opencv_dnn opencv_features2d
)

# The shipped patch-classifier weights (models/patch_lr_v1.txt, written by
# signmap-train-textdet) are compiled in as patch_lr_default_weights.h, so the
# service needs no file at run time. CMake re-runs when the file changes.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/models/patch_lr_v1.txt SIGNMAP_PATCH_LR_V1_WEIGHTS)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS models/patch_lr_v1.txt)
configure_file(patch_lr_default_weights.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/libs/ocr/patch_lr_default_weights.h @ONLY)
target_include_directories(signmap_ocr PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# The classical detectors (morph, MSER, MSER+NMS, patch classifier, doorplate
# filter) and the registry on rendered plates; prints boxes per frame.
signmap_cc_test(
  NAME ocr_detectors_test
  SRCS detectors_test.cc patch_lr_test.cc ocr_test_util.cc
  DEPS signmap::ocr opencv_imgproc opencv_freetype
  LABELS unit
)

# Model-free tests: rectification, model paths and errors, DB post-processing
# and CTC decoding on synthetic inputs.
signmap_cc_test(
  NAME ocr_unit_test
  SRCS rectify_test.cc model_paths_test.cc db_postprocess_test.cc ctc_decode_test.cc
       word_ink_test.cc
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

# The DB detector's second look on simulator door-area frames with ground
# truth (far, blurred hotel5 plates; a frame without its plate). Needs the
# models like ocr_dnn_test; the frames come from libs/eval/door_frames.h.
signmap_cc_test(
  NAME ocr_db_second_look_test
  SRCS db_second_look_test.cc
  DEPS signmap::ocr signmap::eval opencv_imgproc
  LABELS models
  TIMEOUT 300
)

# The second look's plate cues on simulator frames the former cues missed
# (a light plate with legs of wall below it, seed 5 f332), and that frame
# with the plate painted out. Needs the models; a binary of its own to keep
# each under a minute.
signmap_cc_test(
  NAME ocr_plate_cue_frames_test
  SRCS plate_cue_frames_test.cc
  DEPS signmap::ocr signmap::eval opencv_imgproc
  LABELS models
  TIMEOUT 300
)

# Per-call timings on one core: DB detection at several input sizes and
# recognition per crop width.
signmap_cc_binary(
  NAME ocr_dnn_bench
  SRCS ocr_dnn_bench.cc ocr_test_util.cc
  DEPS signmap::ocr opencv_imgproc opencv_freetype benchmark::benchmark
)

# --- Serving side (ocr-service): Tesseract recognizer, safe image decoding,
# the detect -> rectify -> recognize pipeline, engine factory and the
# bounded worker pool. Separate targets so the engine library above stays
# free of Tesseract for tools that do not need it.
signmap_cc_library(
  NAME ocr_tesseract
  SRCS tesseract_recognizer.cc
  HDRS tesseract_recognizer.h
  DEPS signmap::ocr PkgConfig::TESSERACT opencv_imgproc absl::strings absl::synchronization
)

signmap_cc_library(
  NAME ocr_pipeline
  SRCS image_decode.cc ocr_pipeline.cc ocr_engines.cc engine_pool.cc
  HDRS image_decode.h ocr_pipeline.h ocr_engines.h engine_pool.h
  DEPS signmap::ocr signmap::ocr_tesseract opencv_imgcodecs opencv_imgproc absl::status
       absl::statusor absl::strings absl::synchronization absl::time Threads::Threads
)

# Decode edge cases, pipeline and pool with fake engines (no models).
signmap_cc_test(
  NAME ocr_pipeline_unit_test
  SRCS image_decode_test.cc ocr_pipeline_test.cc engine_pool_test.cc
  DEPS signmap::ocr_pipeline opencv_imgcodecs
  LABELS unit
)

# Tesseract on rendered plates (needs Debian's tesseract-ocr-eng data).
signmap_cc_test(
  NAME tesseract_recognizer_test
  SRCS tesseract_recognizer_test.cc ocr_test_util.cc
  DEPS signmap::ocr_tesseract signmap::ocr_pipeline opencv_imgproc opencv_freetype
  LABELS models
  ENV OMP_THREAD_LIMIT=1
)

# Word positions: PP-OCR's CTC steps and Tesseract's word boxes against the
# true ink of rendered words, and word quads through OcrPipeline on rotated
# lines and simulator doorplates (needs the models, like ocr_dnn_test).
signmap_cc_test(
  NAME ocr_word_positions_test
  SRCS word_positions_test.cc word_positions_pipeline_test.cc ocr_test_util.cc
  DEPS signmap::ocr_pipeline signmap::sim opencv_imgproc opencv_freetype
  LABELS models
  ENV OMP_THREAD_LIMIT=1
  TIMEOUT 300
)

# Digits-only PP-OCR on blurred simulator room numbers (true number lines of
# `signmap eval ocr` frames) through the pipeline. Needs the models.
signmap_cc_test(
  NAME ocr_digit_recognition_frames_test
  SRCS digit_recognition_frames_test.cc
  DEPS signmap::ocr_pipeline signmap::eval
  LABELS models
  TIMEOUT 300
)

# Developer probe for recognition misses on the evaluation's door-area
# frames: per-box digits-only reads, crops as PNG, CPU per frame.
signmap_cc_binary(
  NAME ocr_rec_probe
  SRCS ocr_rec_probe.cc
  DEPS signmap::ocr_pipeline signmap::eval opencv_imgcodecs
)

# Developer probe for detection misses on the evaluation's door-area frames:
# first-pass boxes, doorplate and light-plate cues, ink lines, final boxes.
signmap_cc_binary(
  NAME plate_cue_probe
  SRCS plate_cue_probe.cc
  DEPS signmap::ocr signmap::eval opencv_imgcodecs
)
