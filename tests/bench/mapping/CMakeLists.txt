# Mapping figure drivers: simulator.cmake (render figures) and pipeline.cmake
# (registration/import figures) each add their own executables.
include(${CMAKE_CURRENT_SOURCE_DIR}/simulator.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/pipeline.cmake)
