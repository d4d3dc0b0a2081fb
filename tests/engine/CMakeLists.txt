# somkb_engine_test: the engine's unit tests. The library engineer appends
# files (relative to this folder) to SOMKB_ENGINE_TEST_SRCS in library.cmake.
set(SOMKB_ENGINE_TEST_SRCS
  term_test.cc
  reader_writer_test.cc
  solver_test.cc
  cyclic_test.cc
  modules_test.cc
  limits_test.cc
)
include(${CMAKE_CURRENT_SOURCE_DIR}/library.cmake OPTIONAL)
somkb_add_test(somkb_engine_test SRCS ${SOMKB_ENGINE_TEST_SRCS} DEPS somkb::engine)

# `somkb prolog` against swipl -q's output and exit codes (needs the CLI).
if(TARGET somkb)
  add_test(NAME somkb_prolog_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prolog_cli_test.sh $<TARGET_FILE:somkb>)
endif()
