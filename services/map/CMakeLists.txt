# map-service: gRPC adapter (signmap::map_service_lib) over signmap::semantic_map
# and the signmap-map-service executable (issue 4).
signmap_cc_library(
  NAME map_service_lib
  SRCS map_service.cc conversions.cc
  HDRS map_service.h conversions.h
  DEPS signmap::semantic_map signmap::proto_map gRPC::grpc++ absl::status absl::statusor
       absl::strings absl::time
)

signmap_cc_binary(
  NAME signmap-map-service
  SRCS main.cc
  DEPS signmap::map_service_lib signmap::map_store_factory signmap::server_runtime
)

# In-process: the service on a ServiceHost with an OS-chosen port, called over
# a real channel.
signmap_cc_test(
  NAME map_service_test
  SRCS map_service_test.cc
  DEPS signmap::map_service_lib signmap::server_runtime
  LABELS integration
)

# Starts the built binary, SIGKILLs it during a burst of writes, restarts it.
signmap_cc_test(
  NAME map_durability_test
  SRCS map_durability_test.cc
  DEPS signmap::map_service_lib SQLite::SQLite3
  LABELS integration
  TIMEOUT 300
)
target_compile_definitions(map_durability_test PRIVATE
  SIGNMAP_MAP_SERVICE_BINARY="$<TARGET_FILE:signmap-map-service>")
add_dependencies(map_durability_test signmap-map-service)

# Keyframe pages cut by size (keyframes with 10,000 features through a
# default 4 MiB channel), page tokens, and keyframe camera intrinsics.
signmap_cc_test(
  NAME map_service_keyframes_test
  SRCS map_service_keyframes_test.cc
  DEPS signmap::map_service_lib signmap::server_runtime
  LABELS integration
)
