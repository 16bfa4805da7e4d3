# signmap-demo-robot: the simulated robot of the main job (scripts/demo.sh),
# a client of ocr-service, map-service and slam-service (mission.h). The
# library holds the typed clients and the mission so that the test links it.
signmap_cc_library(
  NAME demo_robot_lib
  SRCS service_clients.cc conversions.cc mapping_run.cc navigation_run.cc mission.cc
  HDRS service_clients.h conversions.h mission.h mission_internal.h
  DEPS signmap::sim signmap::placement signmap::planning signmap::datasets
       signmap::proto_map signmap::proto_ocr signmap::proto_slam gRPC::grpc++
       absl::status absl::statusor absl::strings absl::str_format absl::synchronization absl::time
       opencv_core opencv_imgcodecs
)

signmap_cc_binary(
  NAME signmap-demo-robot
  OUTPUT_NAME signmap-demo-robot
  SRCS main.cc
  DEPS signmap::demo_robot_lib signmap::runtime_flags
)

# The mission against the three service binaries on a shortened hotel5
# corridor (needs the PP-OCR models like ocr_service_binary_test).
signmap_cc_test(
  NAME demo_robot_test
  SRCS demo_robot_test.cc
  DEPS signmap::demo_robot_lib signmap::server_runtime_testing
  LABELS models integration
  TIMEOUT 300
)
target_compile_definitions(demo_robot_test PRIVATE
  SIGNMAP_OCR_SERVICE_BINARY="$<TARGET_FILE:signmap-ocr-service>"
  SIGNMAP_MAP_SERVICE_BINARY="$<TARGET_FILE:signmap-map-service>"
  SIGNMAP_SLAM_SERVICE_BINARY="$<TARGET_FILE:signmap-slam-service>")
add_dependencies(demo_robot_test signmap-ocr-service signmap-map-service signmap-slam-service)
