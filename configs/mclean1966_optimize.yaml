# `lincov optimize configs/mclean1966_optimize.yaml` (issue 18): the schedule of observations and
# corrections with the least total RMS velocity correction (FLS, case 1b) whose linearized RMS
# perigee-altitude error is at most the seed's revised value, 1.57 km (seed 001, Results, "Effect
# of changing observation and velocity correction schedule": 2.11 -> 1.57 km). Paths are relative
# to this file. The problem names its scenario instead of repeating it, so it follows the
# scenario's geometry (landing site, entry range angle).
optimize:
  # The scenario (its schedule is the template) and the starts: each seed's schedule, as written,
  # is also evaluated and reported in the scenario's model.
  scenario: mclean1966.yaml
  seeds: [mclean1966.yaml, mclean1966_revised.yaml]
  # Objective: sum over cases of weight x total RMS velocity correction of the law, m/s.
  law: fls
  cases:
    - {id: 1b, weight: 1.0}
  # One block appended to the scenario's three (the revised schedule's: Earth observations after
  # the last standard one at 48 h); its count is enumerated below, 0 = the standard schedule.
  added_observations: {start_h: 49.0, step_h: 0.5, count: 8, body: earth}
  # Continuous decision variables (NLopt COBYLA), h after TEI.
  continuous:
    - {key: "schedule.corrections[0].time_h", min: 2.0, max: 12.0}
    - {key: "schedule.corrections[1].time_h", min: 20.0, max: 40.0}
    - {key: "schedule.corrections[2].time_h", min: 48.5, max: 56.0}
    - {key: "schedule.observations[3].start_h", min: 48.5, max: 53.0}
    - {key: "schedule.observations[3].step_h", min: 0.1, max: 1.0}
  # Discrete decision variables, enumerated: the number of added observations.
  discrete:
    - {key: "schedule.observations[3].count", values: [0, 4, 8, 12, 16]}
  constraints:
    perigee_altitude_rms_km: 1.57
    # No later than the revised schedule's final correction (53.0 h, 4.6 h before entry).
    final_correction_before_entry_h: 4.6
  # The front: the least total correction for 12 perigee-altitude limits.
  pareto: {perigee_altitude_rms_km_min: 1.45, perigee_altitude_rms_km_max: 2.25, points: 12}
  local: {max_evaluations: 300, xtol_h: 0.001}
