# Circumlunar free return with the nonlinear conic guidance laws of Levine (1963), MIT
# Instrumentation Laboratory SGA Memo #52, "Midcourse Guidance" (seed 000). Units are in the key
# names; times in hours.
#
# THE NEAR-SINGULAR CASE, kept for comparison (the default is configs/levine1963.yaml): the site
# given as the lunar-return scenario's Apollo 11 splashdown (13.3 N, 169.15 W). The targeting then
# puts it only alpha0 = 1.83 deg beyond the vacuum perigee, and the angle r0 -> r_L from the
# vehicle to the site at points 4-6 is 172.7 / 168.7 / 160.2 deg: within 20 deg of 180 deg, where
# perigee guidance's plane (through r0 and r_L) is ill-determined. The report's conditioning table
# flags all three points; corrections 4-5 and the inclination change are then far above the seed's
# and the Monte Carlo leaves the linear analysis (up to 19x at procedure 3, point 6).
scenario: circumlunar
name: "Levine (1963) at the Apollo 11 site (near-singular perigee guidance at points 4-6)"

reference:
  # TLI epoch guess, UTC: Apollo 8's translunar injection (1968-12-21 ~15:41 UTC), an Apollo-era
  # circumlunar flight; Ceres moves it by hours so the landing site lies in the return plane.
  epoch_utc: "1968-12-21T15:41:00"
  # Circular Earth parking orbit (Apollo's ~185 km), in the Moon's geocentric orbital plane.
  parking_orbit_altitude_km: 185.0
  # Perilune altitude of the (retrograde, figure-eight) lunar flyby.
  perilune_altitude_km: 150.0
  # Vacuum perigee at the corridor centre, as the lunar-return scenario (configs/mclean1966.yaml).
  vacuum_perigee_altitude_km: 38.0
  # The lunar-return scenario's mid-Pacific site (Apollo 11 splashdown), geodetic; the site given
  # (the other way, reference.perigee_to_site_angle_deg, gives alpha0 and solves the longitude).
  landing_latitude_deg: 13.3
  landing_longitude_deg: -169.15
  # TLI epochs searched within +- this of epoch_utc (days; up to 14.8).
  epoch_search_window_days: 1.0
  # Starting TLI speed (geocentric, km/s): C3 ~ -1.5 km^2/s^2 at 6563 km; the solver scans
  # +-0.03 km/s around it.
  tli_speed_guess_kms: 10.95
  # Starting entry range angle of the one landing model (seed 001 eq. (2)).
  entry_range_angle_guess_rad: 0.4

points:
  # Seed 000 Figure 1 (lost): correction 1 early in the translunar leg.
  point1_after_tli_h: 5.0
  # Correction 3 "within two hours of perilune" (sec. 7).
  point3_before_perilune_h: 1.5
  # Corrections 5 and 6 on the transearth leg (points 2 and 4 are the SOI entry and exit).
  point5_after_soi_exit_h: 24.0
  point6_before_entry_h: 12.0

guidance:
  # Procedures of sec. 8 (1 original, 2 adjust time, 3 improved perigee, 4 at 3 aim for 4) and
  # the sec. 8 rule at point 3.
  procedures: ["1", "2", "3", "4", "rule"]
  # Sec. 8 rule: position guidance to point 4 if it costs less than this, else perilune guidance.
  rule_threshold_mph: 20.0
  # Sec. 7's empirical Delta t_p = 16e-10 r_o (r_p - r'_p): "the change in perigee time due to
  # the correction". Units: hours and statute miles (2.22e-6 s/km^2). Measured on our reference
  # (report table "time_coefficient"): the perigee-time change the law's own correction makes,
  # per unit of achieved r_p change and of r_o, is 2.24e-6, 2.22e-6, 2.52e-6 s/km^2 at points
  # 4, 5, 6; h/km^2 would be 5.8e-6 and s/ft^2 1.7e-2. (The conic family's d t_p / d r_p at a
  # fixed central angle is 10x larger: the insensitive-direction projection of step 4 removes
  # most of that time change.)
  time_coefficient: 16.0e-10
  time_coefficient_units: "h/mi^2"
  # Sec. 5: re-entry at circular speed, "sixteen times as fast as a point fixed to the earth".
  reentry_speed_ratio: 16.0

dynamics:
  # Boost.Odeint RKF78 tolerances (relative; absolute in km, km/s).
  rel_tol: 1.0e-12
  abs_tol: 1.0e-12

# Seed 000 Table 1 "INITIAL ERRORS", RMS at translunar injection, in the injection state's local
# frame: altitude (radial), range (downrange, in the plane), track (along the orbit normal);
# uncorrelated. W: deviations of the actual trajectory; P: uncertainties of the estimate.
initial_errors:
  deviation_position_mi: [11.92, 2.88, 0.74]
  uncertainty_position_mi: [0.96, 1.44, 0.37]
  deviation_velocity_mph: [15.62, 8.88, 10.2]
  uncertainty_velocity_mph: [7.81, 4.44, 5.1]
  # Multiplies all of the above (trade studies: 10 for "ten times worse").
  scale: 1.0

# Seed 000 Table 1 "SYSTEM ERRORS" and the sighting schedule (ours: the seed assumes Battin's
# navigation without giving a schedule).
navigation:
  # Star-horizon sextant angle: sigma^2 = sextant^2 + (horizon / range)^2.
  sextant_arcsec: 10.0
  earth_horizon_mi: 1.0
  moon_horizon_mi: 0.5
  # One sighting an hour from TLI + 1 h to 1 h before the nominal perigee, none in the hour after
  # a correction; each against the nearer body's lit horizon with the catalogue star (24 bright
  # stars) that most reduces the position variance, within the sextant's range and at least
  # 20 deg from the Sun.
  sighting_interval_h: 1.0
  first_sighting_h: 1.0
  quiet_after_correction_h: 1.0
  last_sighting_before_perigee_h: 1.0
  min_star_horizon_deg: 10.0
  max_star_horizon_deg: 120.0
  min_sun_angle_deg: 20.0
  # Velocity-correction errors (1 sigma): magnitude .1 %, angle .1 % read as 1 mrad per axis;
  # the errors in measuring the correction made: .01 %, .01 % (0.1 mrad).
  correction_magnitude: 1.0e-3
  correction_angle_rad: 1.0e-3
  measurement_magnitude: 1.0e-4
  measurement_angle_rad: 1.0e-4

# Whole-flight Monte Carlo with the nonlinear laws (the seed ran 5 samples per procedure).
monte_carlo:
  samples: 1000
  seed: 1963

report:
  # imperial: mph and statute miles as the seed prints them; si: m/s and km.
  units: imperial
