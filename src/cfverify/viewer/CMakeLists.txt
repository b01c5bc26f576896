# The result viewer (docs/viewer.md): the cfverify.viewer/1 data document and the
# self-contained page viewer.html.
#
# The page's script is bundled from viewer/ (its own code and three.js, from npm) by esbuild
# at build time and compiled into the library, so the cfverify binary carries it. That needs
# Node.js and `npm ci` in viewer/, which scripts/install-deps.sh does; without them configuring
# fails with a message that says so (there is no build without the viewer).
set(viewer_dir ${PROJECT_SOURCE_DIR}/viewer)
find_program(CFVERIFY_NODE NAMES node nodejs)
if(NOT CFVERIFY_NODE)
  message(FATAL_ERROR "cfverify: Node.js not found; the viewer page (viewer/) is built with it. "
                      "Run scripts/install-deps.sh as root (it installs nodejs and npm and runs "
                      "`npm ci` in viewer/).")
endif()
foreach(package three esbuild d3-zoom d3-selection)
  if(NOT EXISTS ${viewer_dir}/node_modules/${package}/package.json)
    message(FATAL_ERROR "cfverify: viewer/node_modules/${package} is missing; the viewer page is "
                        "built from it. Run scripts/install-deps.sh as root, or `npm ci` in "
                        "viewer/.")
  endif()
endforeach()

file(GLOB viewer_sources CONFIGURE_DEPENDS ${viewer_dir}/src/*)
set(page_dir ${CMAKE_CURRENT_BINARY_DIR}/page)
add_custom_command(
  OUTPUT ${page_dir}/viewer.js ${page_dir}/template.html
  COMMAND ${CFVERIFY_NODE} ${viewer_dir}/build.mjs ${page_dir}
  DEPENDS ${viewer_dir}/build.mjs ${viewer_dir}/package-lock.json ${viewer_sources}
  WORKING_DIRECTORY ${viewer_dir}
  COMMENT "Bundling the viewer page (viewer/src and three.js) with esbuild"
  VERBATIM)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cc
  COMMAND ${CMAKE_COMMAND} -DSCRIPT=${page_dir}/viewer.js -DTEMPLATE=${page_dir}/template.html
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cc
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${page_dir}/viewer.js ${page_dir}/template.html
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding the viewer page in viewer_assets.cc"
  VERBATIM)

cfverify_add_library(viewer
  SOURCES viewer_data.cc ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cc
  PUBLIC_DEPS cfverify::robot cfverify::contact cfverify::geometry cfverify::common
              nlohmann_json::nlohmann_json
  PRIVATE_DEPS cfverify::io)

cfverify_add_test(cfverify_viewer_test
  SOURCES viewer_data_test.cc shape_mesh_test.cc
  DEPS cfverify::viewer)

if(CFVERIFY_BUILD_TESTS)
  # Writes the browser test's page: the Kuka 361 with a hand-made graph (test data).
  add_executable(cfverify_viewer_test_page viewer_test_page.cc)
  target_link_libraries(cfverify_viewer_test_page PRIVATE cfverify::viewer cfverify::data_dir)
  # Drives that page in headless Chromium through chromedriver (viewer/test/browser_test.mjs);
  # exit code 77 (skipped) only when chromium or chromedriver is not installed.
  # Outside the sanitizer build, also a real generated graph of about 300 states: the page that
  # `cfverify verify` writes for data/scenarios/test/agh_8gon_auto150.yaml (about 12 s; the
  # test makes a 3,000-state page from it). The sanitizers check C++, not the page.
  set(generated_page_args "")
  if(NOT CFVERIFY_SANITIZE)
    set(generated_dir ${CMAKE_CURRENT_BINARY_DIR}/browser_test_generated)
    add_test(NAME cfverify_viewer_generated_page
             COMMAND $<TARGET_FILE:cfverify> verify
                     ${CFVERIFY_DATA_DIR}/scenarios/test/agh_8gon_auto150.yaml -o ${generated_dir})
    set_tests_properties(cfverify_viewer_generated_page PROPERTIES
                         FIXTURES_SETUP viewer_generated_page TIMEOUT 240)
    set(generated_page_args --generated-page ${generated_dir}/viewer.html)
  endif()
  add_test(NAME cfverify_viewer_browser_test
           COMMAND ${CFVERIFY_NODE} ${viewer_dir}/test/browser_test.mjs
                   --page-generator $<TARGET_FILE:cfverify_viewer_test_page>
                   --out ${CMAKE_CURRENT_BINARY_DIR}/browser_test ${generated_page_args})
  # Alone (RUN_SERIAL): it measures how fast a 3,000-state page becomes interactive.
  set_tests_properties(cfverify_viewer_browser_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                       RUN_SERIAL TRUE)
  if(NOT CFVERIFY_SANITIZE)
    set_tests_properties(cfverify_viewer_browser_test PROPERTIES
                         FIXTURES_REQUIRED viewer_generated_page)
  endif()
endif()
