# Module som: the SOM+/KnowRob vocabulary, the writer every producer uses and
# the reader reason's derived state uses (issue 11 item 1). Needs only base,
# store's term type and Eigen: no engine, no reason, no PCL.
somkb_add_library(som
  SRCS reader.cc vocabulary.cc writer.cc
  DEPS somkb::base somkb::store Eigen3::Eigen)
