# Benchmarks (Google Benchmark): timing goals live here, never in unit tests.
foreach(name sim_laser_bench sim_camera_bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cc)
    signmap_cc_binary(NAME ${name} SRCS ${name}.cc DEPS signmap::sim benchmark::benchmark)
  endif()
endforeach()

# Spawns the real signmap-ocr-service and measures latency, accuracy and fleet
# load over gRPC (issue 3 "Serving a fleet"). Targets named here are defined
# later (services/), which CMake resolves at generate time.
signmap_cc_binary(NAME ocr_fleet_bench SRCS ocr_fleet_bench.cc ocr_bench_frames.cc ocr_service_process.cc
  DEPS signmap::sim signmap::proto_ocr signmap::runtime_flags gRPC::grpc++ opencv_imgcodecs)
target_compile_definitions(ocr_fleet_bench PRIVATE
  SIGNMAP_OCR_SERVICE_BINARY="$<TARGET_FILE:signmap-ocr-service>")
add_dependencies(ocr_fleet_bench signmap-ocr-service)

# Per-frame CPU profile of the ocr-service's default read on the evaluation's
# door-area frames: DB passes, second-look windows, recognizer calls; two
# configurations interleaved frame by frame for A/B under the same load.
signmap_cc_binary(NAME ocr_latency_profile SRCS ocr_latency_profile.cc
  DEPS signmap::ocr signmap::ocr_pipeline signmap::eval absl::strings)
