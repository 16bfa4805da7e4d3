signmap_cc_library(
  NAME common
  HDRS status_macros.h sensor_types.h flag_map.h thread_cpu_time.h
  DEPS absl::status absl::statusor Eigen3::Eigen
)

# ParseFlagMap (flag_map.h), the tools' "--name value" parser.
signmap_cc_test(NAME common_flag_map_test SRCS flag_map_test.cc DEPS signmap::common LABELS common)
