# Fuzz harnesses (issue 13 item 4). One source per input format; each
# defines LLVMFuzzerTestOneInput.
#  - SOMKB_FUZZ=ON (clang, its own build folder build-fuzz/, see tools/fuzz):
#    fuzz_<name> executables linked with -fsanitize=fuzzer,address,undefined.
#  - otherwise: replay_<name> executables (replay_main.cc) and a ctest per
#    harness that runs it once over its seeds and regressions/<name>/ (every
#    crash found is kept there), a few seconds in all.
# Seeds are read where they live (the repo's data/ontology/kb, ../shared/data).
set(_fuzz_seed_dir "${CMAKE_CURRENT_SOURCE_DIR}/seeds")
set(_fuzz_reg_dir "${CMAKE_CURRENT_SOURCE_DIR}/regressions")
set(_shared "${PROJECT_SOURCE_DIR}/../shared/data")

# name | sources | libraries | compile definitions | seed folders and files
set(_fuzz_targets ntriples turtle rdfxml prolog request session)
set(_fuzz_ntriples_src rdf_fuzz.cc)
set(_fuzz_ntriples_libs somkb::store)
set(_fuzz_ntriples_defs SOMKB_FUZZ_RDF_FORMAT=kNTriples)
set(_fuzz_ntriples_seeds "${_fuzz_seed_dir}/ntriples")
set(_fuzz_turtle_src rdf_fuzz.cc)
set(_fuzz_turtle_libs somkb::store)
set(_fuzz_turtle_defs SOMKB_FUZZ_RDF_FORMAT=kTurtle)
set(_fuzz_turtle_seeds "${PROJECT_SOURCE_DIR}/data" "${PROJECT_SOURCE_DIR}/ontology")
set(_fuzz_rdfxml_src rdf_fuzz.cc)
set(_fuzz_rdfxml_libs somkb::store)
set(_fuzz_rdfxml_defs SOMKB_FUZZ_RDF_FORMAT=kRdfXml)
set(_fuzz_rdfxml_seeds "${_shared}/knowrob")
set(_fuzz_prolog_src prolog_fuzz.cc)
set(_fuzz_prolog_libs somkb::engine)
set(_fuzz_prolog_seeds "${_fuzz_seed_dir}/prolog" "${PROJECT_SOURCE_DIR}/kb"
    "${PROJECT_SOURCE_DIR}/queries" "${PROJECT_SOURCE_DIR}/src/engine/library")
set(_fuzz_request_src request_fuzz.cc)
set(_fuzz_request_libs somkb::server_core)
set(_fuzz_request_seeds "${_fuzz_seed_dir}/request")
set(_fuzz_session_src session_fuzz.cc)
set(_fuzz_session_libs somkb::server)
set(_fuzz_session_seeds "${_fuzz_seed_dir}/request")

# The PCD reader and the capture folder parsers: mapping's capture.cc,
# pcd_io.cc and camera.cc compiled into the harness with PCL's common/io and
# OpenCV's core/imgproc/imgcodecs only (not the mapping module with CGAL,
# assimp and the rest of PCL), so the fuzz build needs no SOMKB_WITH_MAPPING.
# Left out where PCL or OpenCV is missing, or in a normal build without mapping.
if(SOMKB_FUZZ OR SOMKB_WITH_MAPPING)
  find_package(PCL 1.13 QUIET COMPONENTS common io)
  find_package(OpenCV 4 QUIET COMPONENTS core imgproc imgcodecs)
  if(PCL_FOUND AND OpenCV_FOUND)
    set(_capture_src "${PROJECT_SOURCE_DIR}/src/mapping/capture.cc"
        "${PROJECT_SOURCE_DIR}/src/mapping/pcd_io.cc" "${PROJECT_SOURCE_DIR}/src/mapping/camera.cc")
    set(_capture_libs somkb::base Eigen3::Eigen pcl_common pcl_io opencv_core opencv_imgproc
        opencv_imgcodecs nlohmann_json::nlohmann_json)
    list(APPEND _fuzz_targets pcd capture)
    set(_fuzz_pcd_src pcd_fuzz.cc ${_capture_src})
    set(_fuzz_pcd_libs ${_capture_libs})
    # Small generated clouds only: ../shared's are megabytes (slow to replay under ASan).
    set(_fuzz_pcd_seeds "${_fuzz_seed_dir}/pcd")
    set(_fuzz_capture_src capture_fuzz.cc ${_capture_src})
    set(_fuzz_capture_libs ${_capture_libs})
    set(_fuzz_capture_seeds "${_fuzz_seed_dir}/capture")
  endif()
endif()

foreach(name ${_fuzz_targets})
  if(SOMKB_FUZZ)
    set(_exe fuzz_${name})
    add_executable(${_exe} ${_fuzz_${name}_src})
    target_link_options(${_exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(_exe replay_${name})
    add_executable(${_exe} ${_fuzz_${name}_src} replay_main.cc)
  endif()
  target_include_directories(${_exe} PRIVATE "${PROJECT_SOURCE_DIR}/src")
  target_compile_options(${_exe} PRIVATE ${SOMKB_WARNING_FLAGS})
  target_compile_definitions(${_exe} PRIVATE ${_fuzz_${name}_defs})
  target_link_libraries(${_exe} PRIVATE ${_fuzz_${name}_libs})
  # For tools/fuzz: the seed folders of each harness, one per line.
  string(REPLACE ";" "\n" _seeds "${_fuzz_${name}_seeds}")
  file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/${name}.seeds" "${_seeds}\n")
  if(NOT SOMKB_FUZZ)
    set(_inputs "")
    foreach(s ${_fuzz_${name}_seeds} "${_fuzz_reg_dir}/${name}")
      if(EXISTS "${s}")
        list(APPEND _inputs "${s}")
      endif()
    endforeach()
    add_test(NAME fuzz_replay_${name} COMMAND ${_exe} ${_inputs})
    # Under ASan the replay meets libraptor2's own leak (lsan.supp says which).
    set_tests_properties(
      fuzz_replay_${name}
      PROPERTIES LABELS fuzz TIMEOUT 300 ENVIRONMENT
                 "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")
  endif()
endforeach()
