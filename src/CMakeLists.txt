# Module order follows the dependency graph: base <- store, engine <- reason
# <- mapping <- server <- cli. store and engine know nothing of each other.
add_subdirectory(base)
add_subdirectory(store)
add_subdirectory(engine)
add_subdirectory(reason)
if(SOMKB_WITH_MAPPING)
  add_subdirectory(mapping)
endif()
add_subdirectory(server)
add_subdirectory(cli)
