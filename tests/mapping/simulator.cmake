# Simulator tests: list(APPEND SOMKB_MAPPING_TEST_SRCS sim_..._test.cc)
list(APPEND SOMKB_MAPPING_TEST_SRCS
  ${CMAKE_CURRENT_LIST_DIR}/sim_kitchen_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/sim_renderer_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/sim_capture_test.cc)
# The capture tests read the PNGs and truth.json as any reader would; the
# test target is made after this file is included, so link at the end.
function(_somkb_sim_test_deps)
  if(TARGET somkb_mapping_test)
    target_link_libraries(somkb_mapping_test PRIVATE opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json)
  endif()
endfunction()
cmake_language(DEFER CALL _somkb_sim_test_deps)
