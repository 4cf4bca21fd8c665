# The list of scenario kinds (the only place that names all three).
add_library(lincov_registry STATIC registry.cc)
add_library(lincov::registry ALIAS lincov_registry)
target_link_libraries(lincov_registry PUBLIC lincov::scenario lincov::lunar_return
                                             lincov::circumlunar lincov::mars_approach
                                      PRIVATE lincov_warnings)
