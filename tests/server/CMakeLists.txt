pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(SOMKB_TEST_PNG REQUIRED IMPORTED_TARGET libpng)  # the page .glb tests' atlases
somkb_add_test(somkb_server_test
  SRCS protocol_test.cc server_test.cc kb_server_test.cc http_server_test.cc isolation_test.cc
       faults_test.cc writer_path_test.cc page_glb_test.cc
  DEPS somkb::server PkgConfig::HTTPLIB PkgConfig::SOMKB_TEST_PNG)

# somkb serve/ask/tell through the real binary (output as `somkb query`).
if(TARGET somkb)
  somkb_add_test(somkb_server_cli_test
    SRCS cli_server_test.cc
    DEPS somkb::server)
  target_compile_definitions(somkb_server_cli_test PRIVATE SOMKB_EXE="$<TARGET_FILE:somkb>")
  add_dependencies(somkb_server_cli_test somkb)
endif()

# The map page in a real browser (Debian's chromium via playwright-core from
# tools/web); skipped with the reason when node, chromium or the npm packages
# are missing. The screenshot is kept in the build folder (web/map_page.png).
if(TARGET somkb AND SOMKB_WITH_WEB_PAGE)
  find_program(SOMKB_NODE node)
  if(SOMKB_NODE)
    add_test(NAME somkb_web_page_test
      COMMAND ${SOMKB_NODE} "${CMAKE_CURRENT_SOURCE_DIR}/web/page_test.mjs" $<TARGET_FILE:somkb>
              "${PROJECT_BINARY_DIR}/web")
  else()
    add_test(NAME somkb_web_page_test
      COMMAND sh -c "echo 'skipped: node is not installed: run tools/bootstrap'; exit 77")
  endif()
  set_tests_properties(somkb_web_page_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS browser)
endif()
