# Helpers shared by every module's CMakeLists.txt.

set(SOMKB_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(SOMKB_WERROR)
  list(APPEND SOMKB_WARNING_FLAGS -Werror)
endif()

if(SOMKB_SANITIZERS)
  string(REPLACE ";" "," _somkb_san "${SOMKB_SANITIZERS}")
  add_compile_options(-fsanitize=${_somkb_san} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${_somkb_san})
  # Eigen trusts glibc's malloc alignment except under ASan, where it switches
  # to its own offset-storing allocator; Debian's PCL is built without ASan, so
  # a cloud allocated inside libpcl would be freed by our code with the other
  # scheme. Keep the scheme PCL was built with.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

if(SOMKB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SOMKB_FUZZ needs clang: configure build-fuzz/ with "
                        "-DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14 (tools/fuzz does)")
  endif()
  # Every library is instrumented for coverage; only the harnesses link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1 SOMKB_FUZZING=1)
endif()

# somkb_add_library(NAME SRCS a.cc b.cc DEPS public... PRIVATE_DEPS private...)
# Defines target somkb_NAME with alias somkb::NAME.
function(somkb_add_library name)
  cmake_parse_arguments(ARG "" "" "SRCS;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(somkb_${name} STATIC ${ARG_SRCS})
  add_library(somkb::${name} ALIAS somkb_${name})
  target_include_directories(somkb_${name}
    PUBLIC "${PROJECT_SOURCE_DIR}/include" "${PROJECT_BINARY_DIR}/include"
    PRIVATE "${PROJECT_SOURCE_DIR}/src")
  target_compile_features(somkb_${name} PUBLIC cxx_std_20)
  target_compile_options(somkb_${name} PRIVATE ${SOMKB_WARNING_FLAGS})
  target_link_libraries(somkb_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# somkb_add_test(NAME SRCS a_test.cc ... DEPS libs... [LABELS l...])
# One gtest executable per call; each TEST becomes its own ctest case.
function(somkb_add_test name)
  cmake_parse_arguments(ARG "" "" "SRCS;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SRCS})
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/src" "${PROJECT_SOURCE_DIR}/tests")
  target_compile_options(${name} PRIVATE ${SOMKB_WARNING_FLAGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    SOMKB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SOMKB_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    SOMKB_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY "${PROJECT_BINARY_DIR}"
    PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT 300
    DISCOVERY_TIMEOUT 60)
endfunction()

# somkb_add_tool(NAME SRCS ... DEPS ...): a helper program or benchmark driver.
function(somkb_add_tool name)
  cmake_parse_arguments(ARG "" "" "SRCS;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SRCS})
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/src")
  target_compile_options(${name} PRIVATE ${SOMKB_WARNING_FLAGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  target_compile_definitions(${name} PRIVATE
    SOMKB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SOMKB_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
endfunction()
