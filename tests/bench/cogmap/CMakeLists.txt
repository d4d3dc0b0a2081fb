# Figures of issue 19 (cogmap): the paper's experiment on a simulated
# five-room run, 20 simulated floors, the map in the KB (place_category/3),
# doors in the shared CARMEN logs.
if(TARGET somkb_reason)
  somkb_add_tool(cogmap_figures SRCS cogmap_figures.cc DEPS somkb::cogmap somkb::reason)
  target_compile_definitions(cogmap_figures PRIVATE SOMKB_FIGURES_HAVE_KB=1)
else()
  somkb_add_tool(cogmap_figures SRCS cogmap_figures.cc DEPS somkb::cogmap)
endif()
add_test(NAME cogmap_figures_smoke COMMAND cogmap_figures --floors 2 --no-real --structure-floors 2)
set_tests_properties(cogmap_figures_smoke PROPERTIES LABELS bench TIMEOUT 120)
