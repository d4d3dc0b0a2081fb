# Figures of issue 19 (cogmap): the paper's experiment on a simulated
# five-room run, 20 simulated floors, doors in the shared CARMEN logs.
somkb_add_tool(cogmap_figures SRCS cogmap_figures.cc DEPS somkb::cogmap)
add_test(NAME cogmap_figures_smoke COMMAND cogmap_figures --floors 2 --no-real)
set_tests_properties(cogmap_figures_smoke PROPERTIES LABELS bench TIMEOUT 120)
