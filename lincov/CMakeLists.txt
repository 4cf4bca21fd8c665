# How statistics move: covariance events, cases, Monte Carlo, configuration, the CLI.
add_library(lincov_core STATIC
  lunar_return_report.cc
  sweep.cc
  cli.cc
  placeholder.cc
  schedule.cc
  lunar_return.cc
  engine.cc
  lunar_return_run.cc
  error_budget.cc
  linear_monte_carlo.cc
  results_json.cc
  oem_export.cc
  config_loader.cc
  covariance_events.cc
  psd_check.cc
  entry_phase.cc
  mars_approach_config.cc
  mars_approach.cc
  validation.cc
  circumlunar_config.cc
  circumlunar.cc
  circumlunar_analysis.cc
  circumlunar_monte_carlo.cc
  circumlunar_report.cc
)
add_library(lincov::core ALIAS lincov_core)
# cli.cc (the command line) uses CLI11, header-only.
target_link_libraries(lincov_core PRIVATE CLI11::CLI11)
target_link_libraries(lincov_core PUBLIC lincov::transition lincov::reports yaml-cpp fmt::fmt
                                         nlohmann_json::nlohmann_json Threads::Threads
                                  PRIVATE lincov_warnings)

add_executable(lincov main.cc)
target_link_libraries(lincov PRIVATE lincov::core lincov::reports CLI11::CLI11 lincov_warnings)
# The program lands in build/bin/lincov (build/lincov is this folder's binary directory).
set_target_properties(lincov PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
