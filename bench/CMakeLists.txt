# Benchmarks (Google Benchmark): timing goals live here, never in unit tests.
foreach(name sim_laser_bench sim_camera_bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cc)
    signmap_cc_binary(NAME ${name} SRCS ${name}.cc DEPS signmap::sim benchmark::benchmark)
  endif()
endforeach()
