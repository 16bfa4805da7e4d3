signmap_cc_library(
  NAME common
  HDRS status_macros.h sensor_types.h
  DEPS absl::status absl::statusor Eigen3::Eigen
)
