# The kitchen KB generator: a library (benchmarks generate N-object KBs
# in-process) and the somkb_gen_kitchen program that writes data/kitchen.ttl.
add_library(somkb_kitchen_gen STATIC kitchen_gen.cc)
add_library(somkb::kitchen_gen ALIAS somkb_kitchen_gen)
target_include_directories(somkb_kitchen_gen PUBLIC "${PROJECT_SOURCE_DIR}/tools")
target_compile_features(somkb_kitchen_gen PUBLIC cxx_std_20)
target_compile_options(somkb_kitchen_gen PRIVATE ${SOMKB_WARNING_FLAGS})
target_link_libraries(somkb_kitchen_gen PUBLIC somkb::base somkb::som PRIVATE fmt::fmt)

somkb_add_tool(somkb_gen_kitchen SRCS main.cc DEPS somkb::kitchen_gen CLI11::CLI11 fmt::fmt)
