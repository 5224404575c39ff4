# libFuzzer targets (clang only; configure with -DICUTTER_FUZZ=ON, see scripts/fuzz.sh).
# Every library is built with -fsanitize=fuzzer-no-link,address,undefined by the top-level
# CMakeLists.txt; each target here links libFuzzer's main.
add_library(icutter_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(icutter_fuzz_support PUBLIC icutter_io)

foreach(target obj off ply stl cutfile pipeline)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE icutter_fuzz_support icutter)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# `icutter serve`'s requests, from raw bytes through the guard and the routes.
add_executable(fuzz_serve fuzz_serve.cpp)
target_link_libraries(fuzz_serve PRIVATE icutter_fuzz_support icutter_serve Boost::headers)
target_link_options(fuzz_serve PRIVATE -fsanitize=fuzzer)
