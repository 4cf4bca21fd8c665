# How states move: variational equations, STM tables, Kepler, reference targeting.
add_library(lincov_transition STATIC
  placeholder.cc
)
add_library(lincov::transition ALIAS lincov_transition)
target_link_libraries(lincov_transition PUBLIC lincov::models PRIVATE lincov_warnings)
