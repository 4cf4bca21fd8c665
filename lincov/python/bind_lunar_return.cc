// The lunar return's typed results in Python (r.case("1b").fls ...), lincov.trajectory and
// lincov.sweep. Matrices come out as numpy arrays (copies, or read-only views kept alive by
// their results object), in the engine's units: km, km/s, km^2 .. km^2/s^2, GCRS, TDB s.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <string>
#include <vector>

#include "lincov/config/config_error.h"
#include "lincov/lunar_return/config_loader.h"
#include "lincov/lunar_return/lunar_return.h"
#include "lincov/lunar_return/lunar_return_kind.h"
#include "lincov/lunar_return/lunar_return_run.h"
#include "lincov/lunar_return/results_json.h"
#include "lincov/lunar_return/sweep.h"
#include "lincov/python/bindings.h"
#include "lincov/python/run_guard.h"
#include "models/constants.h"

namespace py = pybind11;

namespace lincov::python {

const ScenarioOutput& OutputOf(const py::object& results);  // module.cc

namespace {

namespace c = lincov::constants;

/// n matrices (R x C each) as one n x R x C numpy array.
template <typename Item, typename Get>
py::array_t<double> Stack(const std::vector<Item>& items, int rows, int cols, Get get) {
  py::array_t<double> out({static_cast<py::ssize_t>(items.size()), static_cast<py::ssize_t>(rows),
                           static_cast<py::ssize_t>(cols)});
  auto a = out.mutable_unchecked<3>();
  for (std::size_t k = 0; k < items.size(); ++k) {
    const auto& m = get(items[k]);
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) a(k, i, j) = m(i, j);
    }
  }
  return out;
}

template <typename Item, typename Get>
py::array_t<double> Column(const std::vector<Item>& items, Get get) {
  py::array_t<double> out(static_cast<py::ssize_t>(items.size()));
  auto a = out.mutable_unchecked<1>();
  for (std::size_t k = 0; k < items.size(); ++k) a(k) = get(items[k]);
  return out;
}

/// The statistics after every event of one case and law.
struct History {
  py::array_t<double> t_tdb_s, t_h, W, P, est_pos_rms_km, est_vel_rms_kms, disp_pos_rms_km,
      disp_vel_rms_kms;
  std::vector<std::string> event;
  std::vector<int> obs_index;
};

History MakeHistory(const EngineResult& e) {
  using H = HistoryRecord;
  History h;
  h.t_tdb_s = Column(e.history, [](const H& r) { return r.t; });
  h.t_h = Column(e.history, [](const H& r) { return r.t_h; });
  h.W = Stack(e.history, 6, 6, [](const H& r) -> const Matrix6d& { return r.W; });
  h.P = Stack(e.history, 6, 6, [](const H& r) -> const Matrix6d& { return r.P; });
  h.est_pos_rms_km = Column(e.history, [](const H& r) { return r.est_pos_rms_km; });
  h.est_vel_rms_kms = Column(e.history, [](const H& r) { return r.est_vel_rms_kms; });
  h.disp_pos_rms_km = Column(e.history, [](const H& r) { return r.disp_pos_rms_km; });
  h.disp_vel_rms_kms = Column(e.history, [](const H& r) { return r.disp_vel_rms_kms; });
  for (const H& r : e.history) {
    h.event.push_back(r.event);
    h.obs_index.push_back(r.obs_index);
  }
  return h;
}

void BindHistory(py::module_& m) {
  py::class_<History>(m, "History",
                      "The statistics of one case and law after every event (injection, each "
                      "observation, each correction, entry), n events.")
      .def_readonly("t_tdb_s", &History::t_tdb_s, "numpy (n,): event time, TDB s past J2000")
      .def_readonly("t_h", &History::t_h, "numpy (n,): event time, hours after injection (TEI)")
      .def_readonly("event", &History::event,
                    "list[str]: 'injection', 'observation', 'correction' or 'end'")
      .def_readonly("obs_index", &History::obs_index,
                    "list[int]: number of observations made so far")
      .def_readonly("W", &History::W,
                    "numpy (n, 6, 6): dispersion covariance W after the event, (C4) recursion, "
                    "GCRS [x y z vx vy vz], km^2, km^2/s, km^2/s^2")
      .def_readonly("P", &History::P,
                    "numpy (n, 6, 6): estimation-error covariance P after the event, GCRS, km^2, "
                    "km^2/s, km^2/s^2")
      .def_readonly("est_pos_rms_km", &History::est_pos_rms_km, "numpy (n,): sqrt(tr P_rr), km")
      .def_readonly("est_vel_rms_kms", &History::est_vel_rms_kms, "numpy (n,): sqrt(tr P_vv), km/s")
      .def_readonly("disp_pos_rms_km", &History::disp_pos_rms_km, "numpy (n,): sqrt(tr W_rr), km")
      .def_readonly("disp_vel_rms_kms", &History::disp_vel_rms_kms,
                    "numpy (n,): sqrt(tr W_vv), km/s");
}

void BindCorrection(py::module_& m) {
  using R = CorrectionRecord;
  const auto ref = py::return_value_policy::reference_internal;
  py::class_<R>(m, "Correction", "One velocity correction of one case and law (seed App. C).")
      .def_readonly("number", &R::number, "int: correction number, 1-based")
      .def_readonly("t_tdb_s", &R::t, "float: time, TDB s past J2000")
      .def_readonly("t_h", &R::t_h, "float: time, hours after injection")
      .def_readonly("G", &R::G, ref, "numpy (3, 6): guidance gain, km/s per [km; km/s]")
      .def_readonly("C", &R::C, ref, "numpy (3, 3): correction covariance (C14), km^2/s^2")
      .def_readonly("commanded", &R::commanded, ref,
                    "numpy (3, 3): commanded part C_d = G (W - P) G^T, km^2/s^2")
      .def_readonly("S", &R::S, ref, "numpy (3, 3): mechanization-error covariance, km^2/s^2")
      .def_readonly("rms_kms", &R::rms_kms, "float: sqrt(tr C), km/s")
      .def_readonly("W_before", &R::W_before, ref,
                    "numpy (6, 6): W just before, the law's recursion, km^2 .. km^2/s^2")
      .def_readonly("W_after", &R::W_after, ref, "numpy (6, 6): W just after, km^2 .. km^2/s^2")
      .def_readonly("W_c4_after", &R::W_c4_after, ref,
                    "numpy (6, 6): W just after, (C4) recursion, km^2 .. km^2/s^2")
      .def_readonly("P_before", &R::P_before, ref, "numpy (6, 6): P just before, km^2 .. km^2/s^2")
      .def_readonly("P_after", &R::P_after, ref, "numpy (6, 6): P just after, km^2 .. km^2/s^2")
      .def_readonly("psi_star", &R::psi_star,
                    "numpy (4, 6) or None: arrival-parameter map of the laws that adjust them");
}

void BindEntry(py::module_& m) {
  py::class_<EntryStatistic>(m, "EntryStatistic", "One RMS landing quantity (seed App. D).")
      .def_readonly("rms", &EntryStatistic::rms, "float: Monte Carlo RMS (unit of the quantity)")
      .def_readonly("ci95_lo", &EntryStatistic::ci95_lo, "float: 95 % interval of rms, low end")
      .def_readonly("ci95_hi", &EntryStatistic::ci95_hi, "float: 95 % interval of rms, high end")
      .def_readonly("linear", &EntryStatistic::linear, "float: sqrt((J W J^T)_kk)")
      .def_readonly("mean", &EntryStatistic::mean, "float: sample mean")
      .def_readonly("mean_square_se", &EntryStatistic::mean_square_se,
                    "float: standard error of the mean square");
  using S = EntryStatistics;
  py::class_<S>(m, "EntryStatistics", "The entry-phase Monte Carlo of one W (seed App. D).")
      .def_readonly("perigee_altitude_km", &S::perigee_altitude_km, "EntryStatistic, km (IV)")
      .def_readonly("crossrange_km", &S::crossrange_km, "EntryStatistic, km (Table V)")
      .def_readonly("entry_range_deviation_km", &S::entry_range_deviation_km,
                    "EntryStatistic, km (Table VI)")
      .def_readonly("landing_time_deviation_s", &S::landing_time_deviation_s,
                    "EntryStatistic, s (Table VII)")
      .def_readonly("samples", &S::samples, "int: samples drawn")
      .def_readonly("failed", &S::failed, "int: samples that did not reach entry")
      .def_readonly("first_failure", &S::first_failure, "str: why the first failed one failed")
      .def_readonly("J", &S::J, py::return_value_policy::reference_internal,
                    "numpy (4, 6): d[perigee alt km, crossrange km, entry range km, landing "
                    "time s]/d[km; km/s]");
  using T = EntryTables;
  py::class_<T>(m, "EntryTables",
                "Tables IV-VII of one law: RMS Monte Carlo values, their 95 % intervals "
                "(lo, hi) and linear values; *_total for FLS include the (C13) adjustments.")
      .def_readonly("perigee_altitude_rms_km", &T::perigee_altitude_rms_km, "float, km")
      .def_readonly("perigee_altitude_rms_km_linear", &T::perigee_altitude_rms_km_linear,
                    "float, km")
      .def_readonly("perigee_altitude_rms_km_ci95", &T::perigee_altitude_rms_km_ci95,
                    "(float, float), km")
      .def_readonly("crossrange_rms_km", &T::crossrange_rms_km, "float, km")
      .def_readonly("crossrange_rms_km_linear", &T::crossrange_rms_km_linear, "float, km")
      .def_readonly("crossrange_rms_km_ci95", &T::crossrange_rms_km_ci95, "(float, float), km")
      .def_readonly("entry_range_deviation_rms_km", &T::entry_range_deviation_rms_km, "float, km")
      .def_readonly("entry_range_total_rms_km", &T::entry_range_total_rms_km, "float, km")
      .def_readonly("landing_time_deviation_rms_s", &T::landing_time_deviation_rms_s, "float, s")
      .def_readonly("landing_time_total_rms_s", &T::landing_time_total_rms_s, "float, s")
      .def_readonly("entry_samples", &T::entry_samples, "int")
      .def_readonly("entry_samples_failed", &T::entry_samples_failed, "int")
      .def_readonly("statistics", &T::statistics, "EntryStatistics: what the tables came from");
}

void BindLaw(py::module_& m) {
  using L = LawResult;
  py::class_<L>(m, "LawResult", "One case flown with one guidance law ('fta' or 'fls').")
      .def_readonly("law", &L::law, "str: 'fta' or 'fls'")
      .def_property_readonly(
          "corrections_rms_mps",
          [](const L& l) { return Column(l.corrections_rms_mps, [](double v) { return v; }); },
          "numpy (m,): RMS of each velocity correction, sqrt(tr C), m/s (Table II)")
      .def_readonly("total_rms_mps", &L::total_rms_mps,
                    "float: sum of the RMS corrections, m/s (Table II)")
      .def_readonly("previous_correction_error_rms_mps", &L::previous_correction_error_rms_mps,
                    "list[float | None]: seed (C16) term, m/s")
      .def_readonly("entry_range_adjustment_rms_km", &L::entry_range_adjustment_rms_km,
                    "float | None (FLS): (C13) entry-range adjustment, km")
      .def_readonly("landing_time_adjustment_rms_s", &L::landing_time_adjustment_rms_s,
                    "float | None (FLS): (C13) landing-time adjustment, s")
      .def_readonly("entry", &L::entry, "EntryTables: entry-phase statistics (Tables IV-VII)")
      .def_readonly("entry_c4", &L::entry_c4, "EntryTables | None (FLS): from the (C4) W")
      .def_property_readonly(
          "corrections", [](const L& l) { return l.engine.corrections; },
          "list[Correction]: every velocity correction")
      .def_property_readonly(
          "C",
          [](const L& l) {
            return Stack(l.engine.corrections, 3, 3,
                         [](const CorrectionRecord& r) -> const Matrix3d& { return r.C; });
          },
          "numpy (m, 3, 3): correction covariance (C14) of each correction, km^2/s^2")
      .def_property_readonly(
          "G",
          [](const L& l) {
            return Stack(l.engine.corrections, 3, 6,
                         [](const CorrectionRecord& r) -> const Matrix36d& { return r.G; });
          },
          "numpy (m, 3, 6): guidance gain of each correction, km/s per [km; km/s]")
      .def_property_readonly(
          "correction_times_h",
          [](const L& l) {
            return Column(l.engine.corrections, [](const CorrectionRecord& r) { return r.t_h; });
          },
          "numpy (m,): correction times, hours after injection")
      .def_property_readonly(
          "kalman_gains",
          [](const L& l) {
            return Stack(l.engine.kalman_gains, 6, 3,
                         [](const Matrix63d& k) -> const Matrix63d& { return k; });
          },
          "numpy (k, 6, 3): Kalman gain of each observation, [km; km/s] per rad (by "
          "observation number - 1)")
      .def_property_readonly(
          "history", [](const L& l) { return MakeHistory(l.engine); },
          "History: W, P and their RMS after every event, with times")
      .def_property_readonly(
          "W_end", [](const L& l) { return l.engine.W_end; },
          "numpy (6, 6): W at entry, the law's recursion, km^2 .. km^2/s^2")
      .def_property_readonly(
          "P_end", [](const L& l) { return l.engine.P_end; },
          "numpy (6, 6): P at entry, km^2 .. km^2/s^2")
      .def_property_readonly(
          "psd_warnings", [](const L& l) { return l.engine.psd_warnings; },
          "int: events after which W or P lost definiteness beyond round-off");
}

void BindCase(py::module_& m) {
  py::class_<CaseResult>(m, "CaseResult", "One case of the lunar return, both laws.")
      .def_property_readonly(
          "id", [](const CaseResult& r) { return r.config.id; }, "str: case id, e.g. '1b'")
      .def_property_readonly(
          "k_sigma", [](const CaseResult& r) { return r.config.k_sigma; },
          "float: injection-covariance scale factor")
      .def_property_readonly(
          "mechanization_errors", [](const CaseResult& r) { return r.config.mechanization_errors; },
          "bool: App. B correction errors on")
      .def_readonly("fta", &CaseResult::fta, "LawResult: fixed time of arrival")
      .def_readonly("fls", &CaseResult::fls, "LawResult: fixed landing site")
      .def_readonly("fls_to_fta_total_ratio", &CaseResult::fls_to_fta_total_ratio,
                    "float: FLS total / FTA total RMS correction");
  py::class_<LunarReturnResults>(m, "LunarReturnResults", "Every case of a lunar-return run.")
      .def_property_readonly(
          "case_ids",
          [](const LunarReturnResults& r) {
            std::vector<std::string> ids;
            for (const CaseResult& cr : r.cases) ids.push_back(cr.config.id);
            return ids;
          },
          "list[str]: the case ids, in config order")
      .def(
          "case",
          [](const LunarReturnResults& r, const std::string& id) -> const CaseResult& {
            for (const CaseResult& cr : r.cases) {
              if (cr.config.id == id) return cr;
            }
            throw py::key_error("case '" + id + "': not in this run");
          },
          py::arg("id"), py::return_value_policy::reference_internal,
          "The case `id` (e.g. '1b'). Raises KeyError.");
  m.def(
      "_lunar_results",
      [](const py::object& results) -> const LunarReturnResults& {
        const LunarReturnResults* r = LunarReturnResultsOf(OutputOf(results));
        if (r == nullptr) throw py::type_error("typed results exist for the lunar return only");
        return *r;
      },
      py::return_value_policy::reference_internal);
}

/// The reference of a lunar-return config: states every step_s from TEI to vacuum perigee
/// (and at every event, entry and perigee), with its arrival parameters.
py::dict Trajectory(const std::string& path, const std::vector<std::string>& overrides,
                    double step_s) {
  if (!(step_s > 0.0)) throw std::invalid_argument("step_s: expected > 0");
  LunarReturnScenario s;
  RunGuarded(1, py::none(),
             [&](const RunContext&) { s = BuildLunarReturn(LoadScenarioConfig(path, overrides)); });
  std::vector<double> times;
  for (double t = s.t_tei(); t < s.t_perigee(); t += step_s) times.push_back(t);
  for (const Event& e : s.events) times.push_back(e.t);
  times.push_back(s.reference.entry_time);
  times.push_back(s.t_perigee());
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  std::vector<Vector6d> states;
  Vector6d x = s.reference.tei_state;
  double t = s.t_tei();
  for (double tk : times) {
    x = s.dynamics.propagator->Propagate(t, x, tk);
    t = tk;
    states.push_back(x);
  }
  const auto& r = s.reference;
  py::dict d;
  d["epochs_tdb_s"] = Column(times, [](double v) { return v; });
  d["t_h"] = Column(times, [&](double v) { return (v - r.tei_time) / c::kSecondsPerHour; });
  py::array_t<double> r_km({static_cast<py::ssize_t>(states.size()), py::ssize_t{3}});
  py::array_t<double> v_kms({static_cast<py::ssize_t>(states.size()), py::ssize_t{3}});
  auto ra = r_km.mutable_unchecked<2>();
  auto va = v_kms.mutable_unchecked<2>();
  for (std::size_t k = 0; k < states.size(); ++k) {
    for (int i = 0; i < 3; ++i) {
      ra(k, i) = states[k](i);
      va(k, i) = states[k](3 + i);
    }
  }
  d["r_km"] = r_km;
  d["v_kms"] = v_kms;
  d["tei_tdb_s"] = r.tei_time;
  d["entry_tdb_s"] = r.entry_time;
  d["perigee_tdb_s"] = r.perigee_time;
  d["landing_tdb_s"] = r.landing_time;
  d["entry_range_angle_rad"] = r.entry_range_angle;
  d["azimuth_rad"] = r.azimuth;
  d["flight_time_s"] = r.landing_time - r.entry_time;
  d["perigee_altitude_km"] = r.perigee_radius_km - c::kRadiusEarth;
  d["perigee_speed_kms"] = r.perigee_speed;
  d["zeta_ref"] = Vector4d(s.zeta_ref);
  d["psi_p"] = Matrix64d(s.psi_p);
  d["summary"] = TrajectorySummary(s);
  d["json_text"] = DumpJson(TrajectoryJson(s));
  return d;
}

/// The sweep's points as rows: varied values, error, then every case's summary.
py::list Sweep(const std::string& path, const std::vector<std::string>& overrides,
               const std::vector<std::string>& vary_texts, const std::string& case_id, int threads,
               const py::object& progress) {
  std::vector<VarySpec> vary;
  for (const std::string& v : vary_texts) vary.push_back(ParseVary(v));
  SweepResults res;
  RunGuarded(threads, progress, [&](const RunContext& context) {
    SweepOptions so;
    so.threads = context.threads;
    so.case_id = case_id;
    so.cancel = context.cancel;
    res = RunSweep(path, overrides, vary, so);
  });
  py::list rows;
  for (const SweepPointResult& p : res.points) {
    py::dict row;
    for (std::size_t k = 0; k < vary.size(); ++k) row[py::str(vary[k].key)] = p.point.values[k];
    row["case"] = res.case_id;
    for (const SweepCaseSummary& cs : p.cases) {
      const std::string prefix = cs.id == res.case_id ? "" : cs.id + ".";
      row[py::str(prefix + "fta_total_rms_mps")] = cs.fta_total_rms_mps;
      row[py::str(prefix + "fls_total_rms_mps")] = cs.fls_total_rms_mps;
      row[py::str(prefix + "fta_final_rms_mps")] = cs.fta_final_rms_mps;
      row[py::str(prefix + "fls_final_rms_mps")] = cs.fls_final_rms_mps;
      row[py::str(prefix + "fta_perigee_altitude_rms_km")] = cs.fta_perigee_altitude_rms_km;
      row[py::str(prefix + "fls_perigee_altitude_rms_km")] = cs.fls_perigee_altitude_rms_km;
    }
    row["error"] = p.error;
    rows.append(row);
  }
  return rows;
}

}  // namespace

void BindLunarReturn(py::module_& m) {
  BindHistory(m);
  BindCorrection(m);
  BindEntry(m);
  BindLaw(m);
  BindCase(m);
  m.def("_trajectory", &Trajectory, py::arg("path"), py::arg("overrides"), py::arg("step_s"));
  m.def("_sweep", &Sweep, py::arg("path"), py::arg("overrides"), py::arg("vary"),
        py::arg("case_id"), py::arg("threads"), py::arg("progress"));
}

}  // namespace lincov::python
