# signmap::trajectory_eval — trajectory association, alignment and the APE /
# RPE metrics with evo's conventions, plus a reader for evo's result files.
find_package(ZLIB REQUIRED)  # evo result zips may be deflated

signmap_cc_library(
  NAME trajectory_eval
  HDRS
    alignment.h
    association.h
    evo_result.h
    metrics.h
    trajectory.h
  SRCS
    alignment.cc
    association.cc
    evo_result.cc
    metrics.cc
    trajectory.cc
  DEPS
    signmap::common
    signmap::datasets
    absl::status
    absl::statusor
    absl::strings
    Eigen3::Eigen
    ZLIB::ZLIB
)

signmap_cc_test(
  NAME trajectory_eval_test
  SRCS trajectory_eval_test.cc evo_agreement_test.cc
  DEPS signmap::trajectory_eval
)
