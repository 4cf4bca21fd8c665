# Google Benchmark programs (issue 6 item 2). Built when LINCOV_BUILD_BENCH is on and the
# benchmark package is found (top-level CMakeLists.txt). Run from anywhere: the scenario file is
# found through LINCOV_SOURCE_DIR.
add_executable(lincov_bench lincov_bench.cc)
target_link_libraries(lincov_bench PRIVATE lincov::core benchmark::benchmark lincov_warnings)
target_compile_definitions(lincov_bench PRIVATE LINCOV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
