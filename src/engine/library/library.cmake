# Owned by the engine library engineer. Append C++ sources (relative to this
# folder) to SOMKB_ENGINE_LIBRARY_SRCS and Prolog files to SOMKB_ENGINE_LIBRARY_PL;
# see src/engine/CMakeLists.txt. library.cc is already listed. The .pl files
# are consulted in this order: error.pl first (the others use its checks).
list(APPEND SOMKB_ENGINE_LIBRARY_PL error.pl lists.pl apply.pl bags.pl modules.pl plunit.pl
  streams.pl assoc.pl dcg.pl)
list(APPEND SOMKB_ENGINE_LIBRARY_SRCS text.cc atoms.cc sort.cc lists.cc format.cc
  streams.cc system.cc http_open.cc frames.cc)
