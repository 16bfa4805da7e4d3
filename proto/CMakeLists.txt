# The only place protoc runs. Each proto library is target signmap_proto_<name>
# (alias signmap::proto_<name>); code includes "signmap/v1/foo.grpc.pb.h".

# signmap_proto_library(NAME n PROTOS a.proto … [DEPS other_proto_target …]
#                       [IMPORT_DIRS dir …])
function(signmap_proto_library)
  cmake_parse_arguments(A "" "NAME" "PROTOS;DEPS;IMPORT_DIRS" ${ARGN})
  set(target signmap_proto_${A_NAME})
  add_library(${target} STATIC ${A_PROTOS})
  target_link_libraries(${target} PUBLIC protobuf::libprotobuf gRPC::grpc++ ${A_DEPS})
  target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
  set(import_dirs ${CMAKE_CURRENT_SOURCE_DIR} ${A_IMPORT_DIRS})
  protobuf_generate(TARGET ${target} LANGUAGE cpp
    IMPORT_DIRS ${import_dirs} PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
  protobuf_generate(TARGET ${target} LANGUAGE grpc
    GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
    PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
    IMPORT_DIRS ${import_dirs} PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
  add_library(signmap::proto_${A_NAME} ALIAS ${target})
endfunction()

# Test-only service used by the server-runtime tests (an echo with a delay).
signmap_proto_library(NAME testing PROTOS signmap/testing/v1/echo.proto)

# grpc.health.v1 from Debian's grpc-proto, compiled here so that servers link
# its descriptors (reflection clients can then call Health/Check) and clients
# get the generated stub. protobuf_generate() would place outputs relative to
# this source dir, which breaks for a file under /usr/share, hence protoc is
# run directly. Code includes "grpc/health/v1/health.grpc.pb.h".
set(SIGNMAP_GRPC_PROTO_DIR /usr/share/grpc-proto CACHE PATH "Root of the grpc-proto files")
set(_health_out ${CMAKE_CURRENT_BINARY_DIR}/grpc/health/v1)
set(_health_srcs ${_health_out}/health.pb.cc ${_health_out}/health.pb.h
                 ${_health_out}/health.grpc.pb.cc ${_health_out}/health.grpc.pb.h)
add_custom_command(
  OUTPUT ${_health_srcs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_health_out}
  COMMAND protobuf::protoc
    -I ${SIGNMAP_GRPC_PROTO_DIR}
    --cpp_out ${CMAKE_CURRENT_BINARY_DIR}
    --grpc_out ${CMAKE_CURRENT_BINARY_DIR}
    --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
    ${SIGNMAP_GRPC_PROTO_DIR}/grpc/health/v1/health.proto
  DEPENDS ${SIGNMAP_GRPC_PROTO_DIR}/grpc/health/v1/health.proto protobuf::protoc
          gRPC::grpc_cpp_plugin
  COMMENT "protoc grpc/health/v1/health.proto"
  VERBATIM)
add_library(signmap_proto_grpc_health STATIC ${_health_srcs})
target_link_libraries(signmap_proto_grpc_health PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(signmap_proto_grpc_health PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
add_library(signmap::proto_grpc_health ALIAS signmap_proto_grpc_health)

# buf lint (STANDARD rules; no buf.yaml) over every .proto below this folder.
add_test(NAME buf_lint
  COMMAND ${PROJECT_SOURCE_DIR}/node_modules/.bin/buf lint
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})

# signmap.v1.MapService and the shared geometry messages (services/map).
signmap_proto_library(NAME map PROTOS signmap/v1/map_service.proto signmap/v1/geometry.proto)

# signmap.v1.OcrService and the shared Image message (services/ocr).
signmap_proto_library(NAME ocr PROTOS signmap/v1/ocr_service.proto signmap/v1/image.proto)

# signmap.v1.SlamService and the shared robot sensor messages (services/slam;
# CameraFrame carries the shared Image of proto_ocr).
signmap_proto_library(NAME slam PROTOS signmap/v1/slam_service.proto signmap/v1/sensors.proto
  DEPS signmap::proto_map signmap::proto_ocr)
