# How statistics move: covariance events, cases, Monte Carlo, configuration, the CLI.
add_library(lincov_core STATIC
  placeholder.cc
)
add_library(lincov::core ALIAS lincov_core)
target_link_libraries(lincov_core PUBLIC lincov::transition yaml-cpp fmt::fmt
                                         nlohmann_json::nlohmann_json Threads::Threads
                                  PRIVATE lincov_warnings)

add_executable(lincov main.cc)
target_link_libraries(lincov PRIVATE lincov::core lincov::reports CLI11::CLI11 lincov_warnings)
