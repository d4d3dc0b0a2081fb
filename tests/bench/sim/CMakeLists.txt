# Simulator figure driver.
# sim_render_bench: render time per frame and for 60 frames, bytes per frame,
# rays per second, against CGAL's AABB tree on the same rays (the peer).
somkb_add_tool(sim_render_bench SRCS render_bench.cc DEPS somkb::sim CGAL::CGAL)
add_test(NAME bench.sim.sim_render_bench
  COMMAND sim_render_bench --frames 2 --width 160 --peer-frames 1)
set_tests_properties(bench.sim.sim_render_bench PROPERTIES LABELS bench TIMEOUT 60)
