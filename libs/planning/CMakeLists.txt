# signmap::planning — path planning on occupancy grids: the inflated costmap
# and A* (the start of the future navigation-service's planner). Pure C++ on
# Eigen and OpenCV's distance transform; no gRPC.
signmap_cc_library(
  NAME planning
  SRCS costmap.cc grid_planner.cc
  HDRS costmap.h grid_planner.h
  DEPS signmap::common signmap::datasets absl::status absl::statusor absl::strings
       absl::str_format opencv_core opencv_imgproc
)

signmap_cc_test(
  NAME planning_test
  SRCS grid_planner_test.cc
  DEPS signmap::planning
  LABELS unit
  TIMEOUT 60
)
