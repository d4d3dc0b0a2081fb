# Simulator sources: list(APPEND SOMKB_MAPPING_SRCS ...), list(APPEND SOMKB_MAPPING_PRIVATE_DEPS ...)
# The kitchen capture simulator (issue 6): procedural kitchen, BVH ray caster
# with the Kinect depth model, TUM RGB-D writer. OpenCV only for PNG coding.
list(APPEND SOMKB_MAPPING_SRCS
  ${CMAKE_CURRENT_LIST_DIR}/sim_kitchen.cc
  ${CMAKE_CURRENT_LIST_DIR}/sim_renderer.cc
  ${CMAKE_CURRENT_LIST_DIR}/sim_capture.cc)
list(APPEND SOMKB_MAPPING_PRIVATE_DEPS opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json Threads::Threads)
