# Pipeline sources (capture readers, preprocessing, registration, import).
# PCL is included only by pcd_io.cc and preprocess.cc (slow headers);
# icp.cc uses FLANN's kd-tree directly; features.cc uses OpenCV.
list(APPEND SOMKB_MAPPING_SRCS
  ${CMAKE_CURRENT_LIST_DIR}/capture.cc
  ${CMAKE_CURRENT_LIST_DIR}/pcd_io.cc
  ${CMAKE_CURRENT_LIST_DIR}/preprocess.cc
  ${CMAKE_CURRENT_LIST_DIR}/features.cc
  ${CMAKE_CURRENT_LIST_DIR}/icp.cc
  ${CMAKE_CURRENT_LIST_DIR}/pose_graph.cc
  ${CMAKE_CURRENT_LIST_DIR}/import.cc
  ${CMAKE_CURRENT_LIST_DIR}/planes.cc
  ${CMAKE_CURRENT_LIST_DIR}/interpret.cc
  ${CMAKE_CURRENT_LIST_DIR}/fronts.cc
  ${CMAKE_CURRENT_LIST_DIR}/evaluate.cc)
list(APPEND SOMKB_MAPPING_PRIVATE_DEPS
  pcl_common pcl_io pcl_features pcl_filters pcl_surface pcl_search pcl_kdtree
  opencv_core opencv_imgproc opencv_imgcodecs opencv_features2d
  nlohmann_json::nlohmann_json Threads::Threads)
# icp.cc uses FLANN directly; its headers need lz4 at link time.
if(TARGET FLANN::FLANN)
  list(APPEND SOMKB_MAPPING_PRIVATE_DEPS FLANN::FLANN)
endif()
# import_kb.cc records imports through the store module.
if(TARGET somkb_store)
  list(APPEND SOMKB_MAPPING_SRCS ${CMAKE_CURRENT_LIST_DIR}/import_kb.cc)
  list(APPEND SOMKB_MAPPING_DEPS somkb::store)
endif()
