#pragma once
// The parts of the Python module _lincov (module.cc binds the scenario interface, the registry
// and the exceptions; bind_lunar_return.cc the lunar return's typed results, trajectory and sweep).
#include <pybind11/pybind11.h>

namespace lincov::python {

/// The lunar-return classes (CaseResult, LawResult, ...) and functions (trajectory, sweep).
void BindLunarReturn(pybind11::module_& m);

}  // namespace lincov::python
