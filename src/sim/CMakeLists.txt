# Module sim: the kitchen capture simulator (issue 6): procedural kitchen, BVH
# ray caster with the Kinect depth model, TUM RGB-D writer. It renders with
# mapping's camera model; OpenCV only for PNG coding.
somkb_add_library(sim
  SRCS kitchen_model.cc renderer.cc simulator.cc
  DEPS somkb::base somkb::mapping Eigen3::Eigen
  PRIVATE_DEPS opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json Threads::Threads)
