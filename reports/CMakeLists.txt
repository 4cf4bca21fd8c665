# How results are shown: tables (md, csv, tex), figures, HTML. Knows nothing of physics.
add_library(lincov_reports STATIC
  placeholder.cc
  table.cc
  atomic_file.cc
  figure.cc
  html_report.cc
  oem.cc
  oem_reader.cc
)
add_library(lincov::reports ALIAS lincov_reports)
target_include_directories(lincov_reports PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lincov_reports PUBLIC fmt::fmt nlohmann_json::nlohmann_json
                                     PRIVATE lincov_warnings)
# oem.h takes 6x6 covariances as Eigen matrices (PackLowerTriangle).
target_link_libraries(lincov_reports PUBLIC Eigen3::Eigen)
