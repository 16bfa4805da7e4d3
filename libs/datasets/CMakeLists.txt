find_package(ZLIB REQUIRED)  # CARMEN logs ship gzip-compressed

signmap_cc_library(
  NAME datasets
  HDRS
    carmen_log.h
    g2o_io.h
    occupancy_map_io.h
    text_datasets.h
    text_io.h
    trajectory_io.h
    tum_rgbd.h
  SRCS
    carmen_log.cc
    g2o_io.cc
    occupancy_map_io.cc
    text_datasets.cc
    text_io.cc
    trajectory_io.cc
    tum_rgbd.cc
  DEPS
    signmap::common
    absl::status
    absl::statusor
    absl::strings
    Eigen3::Eigen
    opencv_core
    opencv_imgcodecs
    yaml-cpp
    ZLIB::ZLIB
)

signmap_cc_test(NAME datasets_text_io_test SRCS text_io_test.cc DEPS signmap::datasets)
signmap_cc_test(NAME datasets_trajectory_io_test SRCS trajectory_io_test.cc DEPS signmap::datasets)
signmap_cc_test(NAME datasets_tum_rgbd_test SRCS tum_rgbd_test.cc DEPS signmap::datasets)
signmap_cc_test(NAME datasets_carmen_log_test SRCS carmen_log_test.cc DEPS signmap::datasets)
signmap_cc_test(NAME datasets_occupancy_map_io_test SRCS occupancy_map_io_test.cc
                DEPS signmap::datasets)
signmap_cc_test(NAME datasets_text_datasets_test SRCS text_datasets_test.cc DEPS signmap::datasets)
signmap_cc_test(NAME datasets_g2o_io_test SRCS g2o_io_test.cc DEPS signmap::datasets)
