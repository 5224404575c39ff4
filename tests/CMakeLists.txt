find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per stage: tests/<stage>_test*.cpp.
function(icutter_test stage)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}_test*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${stage}_test ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp)
  target_include_directories(${stage}_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${stage}_test PRIVATE icutter_${stage} GTest::gtest_main)
  target_compile_definitions(${stage}_test PRIVATE ICUTTER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${stage}_test DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "ICUTTER_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

foreach(stage mesh io geometry field stroke cut session eval serve)
  icutter_test(${stage})
endforeach()
# The server's tests talk HTTP through a small Beast client.
add_library(icutter_test_http STATIC support/http_client.cpp)
target_include_directories(icutter_test_http PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(icutter_test_http PUBLIC Boost::headers Threads::Threads)
target_link_libraries(serve_test PRIVATE icutter_test_http)

# The eval tests also reach the stage's private helpers (the full-segmentation plan).
target_include_directories(eval_test PRIVATE ${PROJECT_SOURCE_DIR}/src)

# The command line as scripts use it.
add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:icutter_cli>)

# The messy-mesh test also runs the icutter command on each file, when it is built (the
# sanitizer subset of .ci/run builds the libraries' tests only).
target_compile_definitions(session_test PRIVATE ICUTTER_CLI_PATH="$<TARGET_FILE:icutter_cli>")

# The web UI in a browser (Debian chromium + playwright-core from web/node_modules).
add_executable(web_fixture web/web_fixture.cpp)
target_link_libraries(web_fixture PRIVATE icutter)
find_program(NODE_PROGRAM node)
add_test(NAME web_ui COMMAND ${NODE_PROGRAM} ${CMAKE_CURRENT_SOURCE_DIR}/web/ui_test.mjs $<TARGET_FILE:icutter_cli>
                             $<TARGET_FILE:web_fixture> ${PROJECT_BINARY_DIR}/web-artifacts)
set_tests_properties(web_ui PROPERTIES TIMEOUT 300)

# The PSB session test names categories as the evaluation does (psb.h).
target_link_libraries(session_test PRIVATE icutter_eval)

# `icutter eval` on a few PSB strokes: the summary line's form and a sane success rate.
add_test(NAME eval_smoke COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/eval/eval_smoke.sh $<TARGET_FILE:icutter_cli>)
set_tests_properties(eval_smoke PROPERTIES SKIP_RETURN_CODE 77 ENVIRONMENT "ICUTTER_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

# icutter serve under load and under SIGKILL during autosaves, over loopback.
if(TARGET icutter_serve)
  add_executable(serve_faults load/serve_faults.cpp)
  target_link_libraries(serve_faults PRIVATE icutter_serve icutter_test_http)
  add_test(NAME serve_load COMMAND serve_faults load $<TARGET_FILE:icutter_cli> 20 8)
  add_test(NAME serve_autosave_kill COMMAND serve_faults kill $<TARGET_FILE:icutter_cli> 10)
  set_tests_properties(serve_load serve_autosave_kill PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
endif()
