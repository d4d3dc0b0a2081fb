# Owned by the engine library engineer: the library's tests, appended to the
# sources of somkb_engine_test (see CMakeLists.txt beside this file).
list(APPEND SOMKB_ENGINE_TEST_SRCS library_test.cc streams_test.cc)
