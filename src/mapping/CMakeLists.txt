# Module mapping: the capture pipeline (pipeline.cmake) and the kitchen
# capture simulator (simulator.cmake) share one target, somkb_mapping.
# PCL, OpenCV and CGAL are PRIVATE here and never appear in public headers.
set(SOMKB_MAPPING_SRCS "")
set(SOMKB_MAPPING_DEPS somkb::base Eigen3::Eigen)
set(SOMKB_MAPPING_PRIVATE_DEPS "")
include(${CMAKE_CURRENT_SOURCE_DIR}/simulator.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/pipeline.cmake)
if(SOMKB_MAPPING_SRCS)
  somkb_add_library(mapping SRCS ${SOMKB_MAPPING_SRCS}
    DEPS ${SOMKB_MAPPING_DEPS} PRIVATE_DEPS ${SOMKB_MAPPING_PRIVATE_DEPS})
  # PCL headers are slow: pipeline sources that include them are few and
  # share this precompiled header.
endif()
