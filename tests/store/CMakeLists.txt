somkb_add_test(somkb_store_test
  SRCS term_test.cc triple_store_test.cc crash_test.cc rdf_io_test.cc group_commit_test.cc
  DEPS somkb::store SQLite::SQLite3 Threads::Threads)
