# Pipeline figure driver: import_figures (registration/import figures of issue 7).
# It links PCL itself only to time PCL's IterativeClosestPoint as the peer,
# and the simulator to make its capture (--make-sim).
somkb_add_tool(import_figures SRCS import_figures.cc
  DEPS somkb::mapping somkb::sim pcl_common pcl_registration pcl_search pcl_kdtree)
add_test(NAME bench.mapping.import_figures
  COMMAND import_figures --smoke --make-sim ${CMAKE_CURRENT_BINARY_DIR}/import_figures_smoke_sim)
set_tests_properties(bench.mapping.import_figures PROPERTIES LABELS bench TIMEOUT 60)
# GCC 12 reports a false -Warray-bounds inside Eigen's umeyama as instantiated
# by PCL's registration headers (PCL's own code, not ours).
target_compile_options(import_figures PRIVATE -Wno-array-bounds)
# Articulation figures (issue 17): joints and fronts learnt from the simulator's episodes.
somkb_add_tool(articulation_figures SRCS articulation_figures.cc
  DEPS somkb::mapping somkb::sim nlohmann_json::nlohmann_json)
add_test(NAME bench.mapping.articulation_figures COMMAND articulation_figures --smoke)
set_tests_properties(bench.mapping.articulation_figures PROPERTIES LABELS bench TIMEOUT 120)
# Interpretation figure driver (issue 16); links PCL's organised segmentation
# only to time OrganizedMultiPlaneSegmentation as the peer.
somkb_add_tool(interpret_figures SRCS interpret_figures.cc
  DEPS somkb::mapping somkb::sim pcl_common pcl_features pcl_segmentation)
add_test(NAME bench.mapping.interpret_figures
  COMMAND interpret_figures --smoke --work ${CMAKE_CURRENT_BINARY_DIR}/interpret_figures_smoke)
set_tests_properties(bench.mapping.interpret_figures PROPERTIES LABELS bench TIMEOUT 120)
# Mesh figures (issue 18): surface, trimming, decimation, texture against PCL Poisson d9.
somkb_add_tool(mesh_figures SRCS mesh_figures.cc DEPS somkb::mapping somkb::sim)
add_test(NAME bench.mapping.mesh_figures
  COMMAND mesh_figures --smoke --work ${CMAKE_CURRENT_BINARY_DIR}/mesh_figures_smoke)
set_tests_properties(bench.mapping.mesh_figures PROPERTIES LABELS bench TIMEOUT 300)
# The surface stage's steps timed on one cloud (tuning between mesh_figures runs).
somkb_add_tool(surface_sweep SRCS surface_sweep.cc DEPS somkb::mapping)
# Objects on supports and plane segmentation speed (issue 16 items 7 and 2):
# times the tests' reference segmentation and PCL's OMPS beside ours.
somkb_add_tool(objects_figures SRCS objects_figures.cc ${PROJECT_SOURCE_DIR}/tests/mapping/planes_reference.cc
  DEPS somkb::mapping somkb::sim pcl_common pcl_features pcl_segmentation)
target_include_directories(objects_figures PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_test(NAME bench.mapping.objects_figures
  COMMAND objects_figures --smoke --work ${CMAKE_CURRENT_BINARY_DIR}/objects_figures_smoke)
set_tests_properties(bench.mapping.objects_figures PROPERTIES LABELS bench TIMEOUT 120)
somkb_add_tool(reg_debug SRCS reg_debug.cc DEPS somkb::mapping opencv_core opencv_imgproc opencv_imgcodecs)
