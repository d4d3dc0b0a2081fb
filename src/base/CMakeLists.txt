somkb_add_library(base
  SRCS status.cc
  DEPS Threads::Threads)
