# What every Monte Carlo shares: per-sample streams, ParallelFor, progress, PSD checks,
# covariance square roots, RMS statistics and their intervals.
add_library(lincov_sampling STATIC psd_check.cc covariance_root.cc statistics.cc)
add_library(lincov::sampling ALIAS lincov_sampling)
target_include_directories(lincov_sampling PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lincov_sampling PUBLIC lincov::models fmt::fmt Threads::Threads
                                      PRIVATE lincov_warnings)
