# Module store: terms, dictionary, quad indexes, SQLite persistence, RDF I/O.
somkb_add_library(store
  SRCS term.cc write_batch.cc dictionary.cc index.cc snapshot.cc triple_store.cc
       sqlite_backend.cc rdf_reader.cc rdf_writer.cc owl_imports.cc
  DEPS somkb::base
  PRIVATE_DEPS SQLite::SQLite3 PkgConfig::RAPTOR2 Threads::Threads)
