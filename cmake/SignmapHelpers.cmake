# signmap_cc_library / signmap_cc_binary / signmap_cc_test: small helpers in the
# manner of absl_cc_library. Each library NAME becomes target signmap_NAME with
# the alias signmap::NAME.
include_guard(GLOBAL)

set(SIGNMAP_COPTS -Wall -Wextra -Wno-unused-parameter)

# signmap_cc_library(NAME n SRCS a.cc … HDRS a.h … DEPS x … [PUBLIC_INCLUDES dir …])
function(signmap_cc_library)
  cmake_parse_arguments(A "" "NAME" "SRCS;HDRS;DEPS;PUBLIC_INCLUDES;COPTS" ${ARGN})
  set(target signmap_${A_NAME})
  if(A_SRCS)
    add_library(${target} STATIC ${A_SRCS} ${A_HDRS})
    target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR} ${A_PUBLIC_INCLUDES})
    target_link_libraries(${target} PUBLIC ${A_DEPS})
    target_compile_options(${target} PRIVATE ${SIGNMAP_COPTS} ${A_COPTS})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${PROJECT_SOURCE_DIR} ${A_PUBLIC_INCLUDES})
    target_link_libraries(${target} INTERFACE ${A_DEPS})
  endif()
  add_library(signmap::${A_NAME} ALIAS ${target})
endfunction()

# signmap_cc_binary(NAME n SRCS … DEPS … [OUTPUT_NAME o])
function(signmap_cc_binary)
  cmake_parse_arguments(A "" "NAME;OUTPUT_NAME" "SRCS;DEPS;COPTS" ${ARGN})
  add_executable(${A_NAME} ${A_SRCS})
  target_include_directories(${A_NAME} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${A_NAME} PRIVATE ${A_DEPS})
  target_compile_options(${A_NAME} PRIVATE ${SIGNMAP_COPTS} ${A_COPTS})
  if(A_OUTPUT_NAME)
    set_target_properties(${A_NAME} PROPERTIES OUTPUT_NAME ${A_OUTPUT_NAME})
  endif()
  set_target_properties(${A_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endfunction()

# signmap_cc_test(NAME n SRCS … DEPS … [LABELS l …]) — a GoogleTest binary whose
# tests are registered with CTest one by one (gtest_discover_tests).
function(signmap_cc_test)
  cmake_parse_arguments(A "" "NAME;TIMEOUT" "SRCS;DEPS;LABELS;COPTS;ENV" ${ARGN})
  add_executable(${A_NAME} ${A_SRCS})
  target_include_directories(${A_NAME} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${A_NAME} PRIVATE ${A_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_options(${A_NAME} PRIVATE ${SIGNMAP_COPTS} ${A_COPTS})
  target_compile_definitions(${A_NAME} PRIVATE
    SIGNMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SIGNMAP_BINARY_DIR="${PROJECT_BINARY_DIR}"
    SIGNMAP_SHARED_DATA_DIR="${SIGNMAP_SHARED_DATA_DIR}")
  set_target_properties(${A_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 300)
  endif()
  set(props TIMEOUT ${A_TIMEOUT})
  if(A_LABELS)
    # CMake 3.25's gtest_discover_tests splits a list-valued property, so a
    # second label would be read as a property name: only the first label is
    # applied (ctest -L FIRST). Put the most useful label first.
    list(GET A_LABELS 0 first_label)
    list(APPEND props LABELS ${first_label})
  endif()
  if(A_ENV)
    list(APPEND props ENVIRONMENT "${A_ENV}")
  endif()
  gtest_discover_tests(${A_NAME}
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
    PROPERTIES ${props}
    DISCOVERY_TIMEOUT 60)
endfunction()
