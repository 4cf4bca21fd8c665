"""lincov from Python: linear covariance analysis of spacecraft midcourse guidance.

The engine of the command line (`lincov run`), called in memory, for trade studies in scripts
and notebooks. Three scenarios, chosen by the config's ``scenario:`` key: the lunar return
(McLean & Cicolani 1965, configs/mclean1966.yaml), the circumlunar flight (Levine 1963,
configs/levine1963.yaml) and the Mars approach (Hamer & Johnson 1972, configs/hamer1972.yaml).

    import lincov
    cfg = lincov.load("configs/mclean1966.yaml", set={"errors.cutoff_sigma_mps": 0.05})
    r = lincov.run(cfg)
    r.case("1b").fls.corrections_rms_mps      # numpy, m/s
    r.json()["kind"]                          # the results.json document, as a dict
    r.tables["table2"]                        # pandas DataFrame, the rows of tables.csv
    r.write_report("report")                  # the directory `lincov run -o report` writes

Units are in the names (_km, _kms, _mps, _s, _h, _rad); matrices are numpy arrays in km,
km/s (covariances km^2, km^2/s, km^2/s^2), GCRS, times TDB seconds past J2000 or hours after
injection. The GIL is released while the engine runs; Ctrl-C (KeyboardInterrupt) stops a run
within about a second.
"""
import io as _io
import json as _json

from . import _lincov
from ._lincov import ConfigError, NumericalError, Config  # noqa: F401

__all__ = ["load", "run", "trajectory", "sweep", "kinds", "Config", "Results", "Trajectory",
           "ConfigError", "NumericalError"]


def _yaml_scalar(value):
    """A Python value as the YAML text of a --set override."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return value
    return _json.dumps(value)  # lists and mappings: JSON is YAML flow syntax


def _overrides(set):
    if set is None:
        return []
    if isinstance(set, dict):
        return [f"{k}={_yaml_scalar(v)}" for k, v in set.items()]
    return [str(s) for s in set]  # already "KEY=VALUE" strings


def kinds():
    """The scenario kinds lincov knows: list of (kind, description)."""
    return _lincov._kinds()


def load(path, set=None):
    """Load and validate a scenario config; nothing is computed.

    path: the YAML file (str or os.PathLike), e.g. "configs/mclean1966.yaml".
    set: overrides by YAML key path, validated like the file and applied in order, as
        `lincov run --set`: a dict {"errors.cutoff_sigma_mps": 0.05,
        "schedule.corrections[2].time_h": 45} (values in the units of the key's name) or a
        list of "KEY=VALUE" strings.
    Returns a Config (kind, name, path, overrides).
    Raises ConfigError (attributes file, line, column, key) with the command line's one-line
    message, e.g. "configs/x.yaml:12:3: errors.cutoff_sigma_mps: expected ..., found ...".
    """
    return _lincov._load(str(path), _overrides(set))


def _config(config):
    return config if isinstance(config, Config) else load(config)


class Results:
    """The in-memory results of one run (what run() returns).

    kind: str, the scenario kind ('lunar_return', 'circumlunar', 'mars_approach').
    summary: str, what `lincov run` prints on the terminal.
    json(): dict, the results.json document (numbers equal to the file's).
    tables: dict {table id: pandas.DataFrame}, each the rows of tables.csv for that table
        (columns table, row, group, column, unit, value; values as tables.csv prints them).
    write_report(dir): writes the report directory of `lincov run -o dir`.
    case(id), case_ids: the lunar return's typed results (LunarReturnResults).
    """

    def __init__(self, native):
        self._native = native
        self._json = None
        self._tables = None

    @property
    def kind(self):
        """str: the scenario kind."""
        return self._native.kind

    @property
    def summary(self):
        """str: the terminal summary of `lincov run`."""
        return self._native.summary

    def json(self):
        """The results.json document as a dict (a fresh copy each call)."""
        if self._json is None:
            self._json = self._native._json_text()
        return _json.loads(self._json)

    @property
    def tables(self):
        """dict {table id: pandas.DataFrame}: the rows of tables.csv, table by table."""
        if self._tables is None:
            import pandas as pd
            frame = pd.read_csv(_io.StringIO(self._native._tables_csv()))
            self._tables = {tid: g.reset_index(drop=True)
                            for tid, g in frame.groupby("table", sort=False)}
        return self._tables

    def write_report(self, dir, formats="md,csv,tex,json", threads=None, progress=None):
        """Write the report directory (tables.md/csv/tex, results.json, figures/*.svg,
        index.html), replaced atomically: the directory `lincov run -o dir` writes.

        dir: a new or empty directory, or a previous lincov report.
        formats: comma list of md, csv, tex, json (figures and index.html are always written).
        threads: gnuplot processes at a time (default: the number of CPUs).
        progress: as for run().
        """
        self._native._write_report(str(dir), formats, threads, progress)

    def _lunar(self):
        return _lincov._lunar_results(self._native)

    @property
    def case_ids(self):
        """list[str]: the lunar return's case ids, in config order."""
        return self._lunar().case_ids

    def case(self, id):
        """The lunar return's case `id` (e.g. "1b"): CaseResult with .fta and .fls
        (LawResult: corrections_rms_mps numpy m/s, total_rms_mps m/s, C (m,3,3) km^2/s^2,
        G, kalman_gains, history (W, P (n,6,6) km^2.., t_tdb_s, t_h), entry (Tables IV-VII)).
        Raises TypeError for another scenario, KeyError for an unknown id."""
        return self._lunar().case(id)

    def __repr__(self):
        return f"<lincov.Results {self.kind}>"


def run(config, threads=None, seed=None, progress=None):
    """Run a config's scenario in memory (any of the three) and return its Results.

    config: a Config from load(), or a path (loaded without overrides).
    threads: worker threads, >= 1 (default: the number of CPUs); the results never depend on it.
    seed: the scenario's Monte Carlo seed (lunar return: entry.seed; circumlunar and Mars:
        monte_carlo.seed), as `lincov run --seed`; default: the config's.
    progress: None, or a callable progress(stage: str, done: int, total: int), called on the
        calling thread as work advances.
    The GIL is released while the engine runs; KeyboardInterrupt (Ctrl-C) cancels the run
    within about a second. Raises ConfigError, ValueError (a bad request), NumericalError or
    RuntimeError (a numerical failure: the command line's exit 1).
    """
    return Results(_lincov._run(_config(config), threads, seed, progress))


class Trajectory:
    """The targeted reference of a lunar-return config (trajectory()).

    epochs_tdb_s: numpy (n,), TDB s past J2000, every step_s from TEI to vacuum perigee, plus
        every event, entry and perigee.
    t_h: numpy (n,), hours after TEI.
    r_km, v_kms: numpy (n, 3), GCRS position (km) and velocity (km/s).
    tei_tdb_s, entry_tdb_s, perigee_tdb_s, landing_tdb_s: float, TDB s.
    entry_range_angle_rad (phi), azimuth_rad (alpha), flight_time_s (t_F), perigee_altitude_km,
    perigee_speed_kms (V_p): the arrival parameters.
    zeta_ref: numpy (4,), [phi rad, alpha rad, t_L TDB s, V_p km/s]; psi_p: numpy (6, 4), (A9).
    summary: str, what `lincov trajectory` prints; json(): dict, its --json document.
    """

    def __init__(self, d):
        self._json_text = d.pop("json_text")
        self.__dict__.update(d)

    def json(self):
        """The document `lincov trajectory --json FILE` writes, as a dict."""
        return _json.loads(self._json_text)

    def __repr__(self):
        return f"<lincov.Trajectory {len(self.epochs_tdb_s)} states>"


def trajectory(config, step_s=600.0):
    """Target the reference of a lunar-return config and return it as a Trajectory.

    config: a Config from load() or a path. step_s: state spacing, s (default 600).
    """
    cfg = _config(config)
    if cfg.kind != "lunar_return":
        raise ValueError(f"{cfg.path}: trajectory() takes a lunar_return config, found {cfg.kind}")
    return Trajectory(_lincov._trajectory(cfg.path, list(cfg.overrides), float(step_s)))


def _vary_text(key, values):
    if isinstance(values, str):
        return f"{key}={values}"  # "V1,V2,..." or "START:STOP:STEP"
    return f"{key}=" + ",".join(_yaml_scalar(v) for v in values)


def sweep(config, vary, case=None, threads=None, seed=None, progress=None):
    """The lunar return over a grid of config values (`lincov sweep`), as a pandas DataFrame.

    config: a Config (its overrides apply first) or a path.
    vary: {key: values}: values a list, or "START:STOP:STEP" (STOP included) or "V1,V2"; the
        grid is the cartesian product, the first key varying slowest.
    case: the case summarised without prefix (default 1b, or the first case).
    Returns one row per grid point: the varied values (float when numeric), "case", then for
    that case fta/fls_total_rms_mps, fta/fls_final_rms_mps (m/s), fta/fls_perigee_altitude_rms_km
    (km), the same for every other case prefixed "ID.", and "error" (empty, or the point's
    numerical failure).
    """
    import pandas as pd
    cfg = _config(config)
    if cfg.kind != "lunar_return":
        raise ValueError(f"{cfg.path}: sweep() takes a lunar_return config, found {cfg.kind}")
    overrides = list(cfg.overrides)
    if seed is not None:
        overrides.append(f"entry.seed={int(seed)}")
    texts = [_vary_text(k, v) for k, v in vary.items()]
    rows = _lincov._sweep(cfg.path, overrides, texts, case or "", threads or _cpus(), progress)
    frame = pd.DataFrame(rows)
    for key in vary:
        try:
            frame[key] = pd.to_numeric(frame[key])
        except (ValueError, TypeError):
            pass
    return frame


def _cpus():
    import os
    return max(1, os.cpu_count() or 1)
