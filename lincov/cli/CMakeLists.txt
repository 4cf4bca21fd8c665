# The command line only: parses options, dispatches to a scenario, prints.
add_library(lincov_cli STATIC cli.cc)
target_link_libraries(lincov_cli PUBLIC lincov::core PRIVATE CLI11::CLI11 lincov_warnings)

add_executable(lincov main.cc)
target_link_libraries(lincov PRIVATE lincov_cli lincov_warnings)
# The program lands in build/bin/lincov (build/lincov is this folder's binary directory).
set_target_properties(lincov PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
