# Simulator tests. The capture tests read the PNGs and truth.json as any
# reader would, hence OpenCV and nlohmann_json.
somkb_add_test(somkb_sim_test
  SRCS kitchen_model_test.cc renderer_test.cc simulator_test.cc
  DEPS somkb::sim opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json)
