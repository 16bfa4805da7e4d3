# signmap::text — string algorithms for OCR evaluation and the map-service:
# UTF-8 handling, Needleman–Wunsch merging of text observations, Smith–Waterman
# place search and recognition metrics (papers 001 §IV-C/D, 003 §4.3).
signmap_cc_library(
  NAME text
  SRCS unicode.cc alignment.cc observation_merge.cc search.cc metrics.cc
  HDRS unicode.h alignment.h observation_merge.h search.h metrics.h
  DEPS signmap::common absl::status absl::statusor absl::strings Eigen3::Eigen
)

signmap_cc_test(
  NAME text_alignment_test
  SRCS alignment_test.cc observation_merge_test.cc
  DEPS signmap::text
  LABELS unit
)

signmap_cc_test(
  NAME text_search_test
  SRCS search_test.cc
  DEPS signmap::text
  LABELS unit
)

signmap_cc_test(
  NAME text_metrics_test
  SRCS metrics_test.cc unicode_test.cc
  DEPS signmap::text
  LABELS unit
)

# Micro-benchmark of place search (goal: p99 <= 5 ms per query over 10,000
# landmarks) and of the two end-gap readings of paper 001.
signmap_cc_binary(
  NAME text_bench
  SRCS text_bench.cc
  DEPS signmap::text benchmark::benchmark
)
