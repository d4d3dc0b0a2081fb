# Geometry figures: box overlap by the separating-axis test against libccd's
# GJK and MPR (on corner sets and with a box support function), and the cost
# of the exact box IoU. Links libccd itself for the support-function peer.
somkb_add_tool(geometry_bench SRCS box_overlap_bench.cc DEPS somkb::geometry PkgConfig::CCD)
target_include_directories(geometry_bench PRIVATE "${PROJECT_SOURCE_DIR}/tests")
add_test(NAME bench.geometry.geometry_bench COMMAND geometry_bench --pairs 2000 --reps 1)
set_tests_properties(bench.geometry.geometry_bench PROPERTIES LABELS bench TIMEOUT 60)
