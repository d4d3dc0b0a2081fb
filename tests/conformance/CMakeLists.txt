# The INRIA ISO conformance suite (issue 3): a runner library shared by the
# ctest (label conformance) and the somkb_conformance command that
# tools/conformance runs. The suite itself is read in place from
# ../shared/conformance/inriasuite; the test skips when it is absent.
add_library(somkb_conformance_runner STATIC inriasuite_runner.cc)
target_include_directories(somkb_conformance_runner
  PUBLIC "${PROJECT_SOURCE_DIR}/tests"
  PRIVATE "${PROJECT_SOURCE_DIR}/src")
target_compile_options(somkb_conformance_runner PRIVATE ${SOMKB_WARNING_FLAGS})
target_compile_definitions(somkb_conformance_runner PRIVATE
  SOMKB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(somkb_conformance_runner PUBLIC somkb::engine)

somkb_add_test(somkb_conformance_test
  SRCS inriasuite_test.cc
  DEPS somkb_conformance_runner
  LABELS conformance)

somkb_add_tool(somkb_conformance
  SRCS conformance_main.cc
  DEPS somkb_conformance_runner)
target_include_directories(somkb_conformance PRIVATE "${PROJECT_SOURCE_DIR}/tests")
