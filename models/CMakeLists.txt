# Physics: gravity, ephemerides, time, observation models, error models, guidance, landing.
add_library(lincov_models STATIC
  time_scales.cc
  reference_frames.cc
  kepler.cc
  ephemeris.cc
  gravity.cc
  earth_rotation.cc
  landing.cc
  arrival_map.cc
  guidance.cc
  observation.cc
  mechanization.cc
  approach_guidance.cc
  mars_dynamics.cc
  circumlunar_guidance.cc
  star_horizon.cc
  ground_station.cc
  visibility.cc
  radiometric.cc
  angle_error_partials.cc
)
add_library(lincov::models ALIAS lincov_models)
target_include_directories(lincov_models PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lincov_models PUBLIC Eigen3::Eigen Ceres::ceres erfa::erfa Boost::boost
                                    PRIVATE lincov_warnings)
