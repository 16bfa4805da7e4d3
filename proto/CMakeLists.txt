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
