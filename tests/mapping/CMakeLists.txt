# Pipeline tests: capture readers, preprocessing, registration, import. They
# generate their captures with the simulator, so they link somkb_sim too.
set(_somkb_mapping_test_srcs capture_test.cc registration_test.cc import_test.cc articulation_test.cc
  robust_registration_test.cc
  episode_test.cc interpret_test.cc interpret_kb_test.cc episode_kb_test.cc
  surface_objects_test.cc planes_reference.cc real_frames_test.cc)
# The CLI tests run the real somkb executable (simulate, import) on temp folders.
if(TARGET somkb)
  list(APPEND _somkb_mapping_test_srcs cli_test.cc articulation_cli_test.cc)
endif()
somkb_add_test(somkb_mapping_test SRCS ${_somkb_mapping_test_srcs} DEPS somkb::mapping somkb::sim)
if(TARGET somkb)
  add_dependencies(somkb_mapping_test somkb)
  target_compile_definitions(somkb_mapping_test PRIVATE SOMKB_CLI_BINARY="$<TARGET_FILE:somkb>")
endif()
# The mesh stage (issue 18): surface, texture, export, on rendered box scenes.
somkb_add_test(somkb_mesh_test SRCS surface_test.cc texture_test.cc mesh_export_test.cc mesh_kb_test.cc
  DEPS somkb::mapping somkb::sim)
