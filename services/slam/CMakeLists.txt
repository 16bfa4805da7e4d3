# slam-service: gRPC adapter (signmap::slam_service_lib) over signmap::laser
# and signmap::vslam sessions, its map-service client, and the
# signmap-slam-service executable (issue 5).
signmap_cc_library(
  NAME slam_service_lib
  SRCS slam_session.cc slam_session_camera.cc camera_stream.cc camera_trajectory.cc
       camera_image.cc slam_service.cc map_client.cc conversions.cc visual_map_check.cc
       slam_service_guards.cc
  HDRS slam_session.h camera_stream.h camera_trajectory.h camera_image.h slam_service.h
       map_client.h conversions.h visual_map_check.h
  DEPS signmap::laser signmap::vslam signmap::bow signmap::proto_slam signmap::proto_map
       signmap::proto_ocr signmap::server_runtime gRPC::grpc++ opencv_imgcodecs opencv_imgproc
       absl::status absl::statusor absl::strings absl::str_format absl::synchronization
       absl::time
)

signmap_cc_binary(
  NAME signmap-slam-service
  SRCS main.cc
  DEPS signmap::slam_service_lib signmap::server_runtime
)

# Session logic without gRPC: odometry interpolation, input checks, keyframes.
signmap_cc_test(
  NAME slam_session_test
  SRCS slam_session_test.cc
  DEPS signmap::slam_service_lib signmap::laser_test_util
  LABELS unit
)

# The camera trajectory anchored on keyframes, on a hand-made visual map.
signmap_cc_test(
  NAME camera_trajectory_test
  SRCS camera_trajectory_test.cc
  DEPS signmap::slam_service_lib
  LABELS unit
)

# In-process: slam-service and a real map-service (SQLite in a temp dir) on
# ServiceHosts with OS-chosen ports, called over real channels with simulator
# drives of hotel5.
signmap_cc_test(
  NAME slam_service_test
  SRCS slam_service_test.cc
  DEPS signmap::slam_service_lib signmap::map_service_lib signmap::server_runtime_testing
       signmap::laser_test_util
  LABELS integration
)

signmap_cc_test(
  NAME slam_service_bad_input_test
  SRCS slam_service_bad_input_test.cc
  DEPS signmap::slam_service_lib signmap::map_service_lib signmap::server_runtime_testing
       signmap::laser_test_util
  LABELS integration
)

# Camera + laser + odometry streams from the simulator (libs/vslam SimDrive)
# scored against the truth, place recognition, the visual map stored in
# map-service, and bad camera input.
signmap_cc_test(
  NAME slam_service_camera_test
  SRCS slam_service_camera_test.cc
  DEPS signmap::slam_service_lib signmap::map_service_lib signmap::server_runtime_testing
       signmap::laser_test_util signmap::vslam_sim opencv_imgcodecs opencv_imgproc
  LABELS integration
)

# Starts the built map-service and slam-service binaries and runs the
# docs/slam-service.md calls with `buf curl` through reflection.
signmap_cc_test(
  NAME slam_service_binary_test
  SRCS slam_service_binary_test.cc
  DEPS signmap::server_runtime_testing signmap::sim_core opencv_imgcodecs absl::strings
  LABELS integration
)
target_compile_definitions(slam_service_binary_test PRIVATE
  SIGNMAP_SLAM_SERVICE_BINARY="$<TARGET_FILE:signmap-slam-service>"
  SIGNMAP_MAP_SERVICE_BINARY="$<TARGET_FILE:signmap-map-service>")
add_dependencies(slam_service_binary_test signmap-slam-service signmap-map-service)

# Mapping with a camera stores the visual map (keyframes with features,
# points) in map-service; a LOCALIZATION session with a camera loads it and
# tracks a second hotel5 drive against it, scored against the truth; the
# stored map stays unchanged. Plus the refusals.
signmap_cc_test(
  NAME slam_service_localization_test
  SRCS slam_service_localization_test.cc
  DEPS signmap::slam_service_lib signmap::map_service_lib signmap::server_runtime_testing
       signmap::laser_test_util signmap::vslam_sim opencv_imgcodecs opencv_imgproc
  LABELS integration
)

# The guards around a stored visual map: a LOCALIZATION camera that differs
# from the mapping camera, a second MAPPING session on a map with a visual
# map or beside a live camera MAPPING session, a visual map stored
# meanwhile — each refused naming the field, the stored map byte-identical.
signmap_cc_test(
  NAME slam_service_visual_map_test
  SRCS slam_service_visual_map_test.cc
  DEPS signmap::slam_service_lib signmap::map_service_lib signmap::server_runtime_testing
       signmap::laser_test_util opencv_imgcodecs opencv_imgproc
  LABELS integration
)

# Visual loop closing through the service on the `loop` world: a MAPPING
# session reports the loop closure and stores the corrected visual map
# (scored against the simulator's truth); a LOCALIZATION session on that map
# never closes a loop and leaves the stored map byte-identical.
signmap_cc_test(
  NAME slam_service_loop_test
  SRCS slam_service_loop_test.cc
  DEPS signmap::slam_service_lib signmap::map_service_lib signmap::server_runtime_testing
       signmap::laser_test_util signmap::vslam_sim opencv_imgcodecs opencv_imgproc
  LABELS integration
)
