# Golden queries: queries/*.pl with their .expected answers on data/kitchen.ttl.
somkb_add_test(somkb_golden_test
  SRCS golden_test.cc
  DEPS somkb::reason
  LABELS golden)
