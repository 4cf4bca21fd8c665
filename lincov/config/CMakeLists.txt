# One YAML toolkit for every scenario's schema: located errors, overrides, ranges, "did you mean".
# Depends on no other lincov/ folder.
add_library(lincov_config STATIC config_error.cc config_text.cc yaml_source.cc schema.cc)
add_library(lincov::config ALIAS lincov_config)
target_include_directories(lincov_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lincov_config PUBLIC yaml-cpp fmt::fmt Eigen3::Eigen PRIVATE lincov_warnings)
