# Module mapping: the capture pipeline (capture readers, preprocessing,
# registration, pose graph, import). PCL, OpenCV and CGAL are PRIVATE here and
# never appear in public headers. PCL is included only by pcd_io.cc and
# preprocess.cc (slow headers); icp.cc uses FLANN's kd-tree directly;
# features.cc uses OpenCV. The simulator is its own module (src/sim), which
# depends on this one's capture types, never the other way round.
set(_somkb_mapping_srcs
  camera.cc capture.cc pcd_io.cc preprocess.cc features.cc icp.cc pose_graph.cc import.cc
  articulation.cc episode.cc planes.cc interpret.cc fronts.cc evaluate.cc)
set(_somkb_mapping_deps somkb::base Eigen3::Eigen)
set(_somkb_mapping_private_deps
  pcl_common pcl_io pcl_features pcl_filters pcl_surface pcl_search pcl_kdtree
  opencv_core opencv_imgproc opencv_imgcodecs opencv_features2d
  nlohmann_json::nlohmann_json Threads::Threads)
# icp.cc uses FLANN directly; its headers need lz4 at link time.
if(TARGET FLANN::FLANN)
  list(APPEND _somkb_mapping_private_deps FLANN::FLANN)
endif()
# import_kb.cc records imports through the knowledge base's API (som writer).
if(TARGET somkb_reason)
  list(APPEND _somkb_mapping_srcs import_kb.cc interpret_kb.cc episode_kb.cc articulation_kb.cc)
  list(APPEND _somkb_mapping_deps somkb::reason somkb::som somkb::geometry)
endif()
somkb_add_library(mapping SRCS ${_somkb_mapping_srcs}
  DEPS ${_somkb_mapping_deps} PRIVATE_DEPS ${_somkb_mapping_private_deps})
