# Module reason: RDF/OWL predicates, perceptions, spatial computables and units
# over the store and the engine (issue 4).
set(SOMKB_REASON_SRCS
  spatial.cc
  spatial_index.cc
  timeline.cc
  units.cc
  world_state.cc
)
somkb_add_library(reason
  SRCS ${SOMKB_REASON_SRCS}
  DEPS somkb::base Eigen3::Eigen)
