# Module mapping: the capture pipeline (capture readers, preprocessing,
# registration, pose graph, import). PCL, OpenCV and CGAL are PRIVATE here and
# never appear in public headers. PCL is included only by pcd_io.cc and
# preprocess.cc (slow headers); icp.cc uses FLANN's kd-tree directly;
# features.cc uses OpenCV. The simulator is its own module (src/sim), which
# depends on this one's capture types, never the other way round.
set(_somkb_mapping_srcs
  camera.cc capture.cc pcd_io.cc preprocess.cc features.cc icp.cc pose_graph.cc import.cc
  articulation.cc episode.cc planes.cc interpret.cc fronts.cc evaluate.cc surface_objects.cc evaluate_objects.cc truth.cc
  surface.cc poisson.cc texture.cc mesh_export.cc mesh.cc)
set(_somkb_mapping_deps somkb::base Eigen3::Eigen)
set(_somkb_mapping_private_deps
  pcl_common pcl_io pcl_features pcl_filters pcl_surface pcl_search pcl_kdtree
  opencv_core opencv_imgproc opencv_imgcodecs opencv_features2d
  nlohmann_json::nlohmann_json Threads::Threads)
# The mesh stage (issue 18): assimp for export; decimate.cc, which uses CGAL's
# GPL-3.0-or-later Surface_mesh_simplification and Polygon_mesh_processing, is
# a target of its own so that CGAL's flags (-frounding-math) stay out of the
# other files and the GPL part is one visible unit (see LICENSE).
add_library(somkb_mapping_gpl STATIC decimate.cc)
target_include_directories(somkb_mapping_gpl PRIVATE
  "${PROJECT_SOURCE_DIR}/include" "${PROJECT_BINARY_DIR}/include" "${PROJECT_SOURCE_DIR}/src")
# GCC 12 reports a false -Wmaybe-uninitialized in Eigen as CGAL's
# Garland-Heckbert quadrics instantiate it (CGAL's code, not ours).
target_compile_options(somkb_mapping_gpl PRIVATE ${SOMKB_WARNING_FLAGS} -Wno-maybe-uninitialized)
target_link_libraries(somkb_mapping_gpl PRIVATE somkb::base Eigen3::Eigen CGAL::CGAL)
list(APPEND _somkb_mapping_private_deps somkb_mapping_gpl assimp::assimp meshoptimizer::meshoptimizer)
# icp.cc uses FLANN directly; its headers need lz4 at link time.
if(TARGET FLANN::FLANN)
  list(APPEND _somkb_mapping_private_deps FLANN::FLANN)
endif()
# import_kb.cc records imports through the knowledge base's API (som writer).
if(TARGET somkb_reason)
  list(APPEND _somkb_mapping_srcs import_kb.cc interpret_kb.cc episode_kb.cc articulation_kb.cc mesh_kb.cc)
  list(APPEND _somkb_mapping_deps somkb::reason somkb::som somkb::geometry)
endif()
somkb_add_library(mapping SRCS ${_somkb_mapping_srcs}
  DEPS ${_somkb_mapping_deps} PRIVATE_DEPS ${_somkb_mapping_private_deps})
