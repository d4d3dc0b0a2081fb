somkb_add_test(somkb_base_test SRCS status_test.cc DEPS somkb::base)
