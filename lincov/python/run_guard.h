#pragma once
// Runs engine work from Python: on a worker thread, the GIL released, interruptible.
//
// The calling (Python) thread waits for the worker with the GIL released and, every
// kPythonPoll, takes the GIL back to deliver the queued progress calls and to run the signal
// handlers (PyErr_CheckSignals). When a handler raises (Ctrl-C: KeyboardInterrupt) or the
// progress callback raises, the RunContext's cancel flag is set; the scenarios check it at
// least every sample or case (lincov/scenario/scenario.h), the worker stops with Interrupted,
// and the Python exception is re-raised once the worker has joined.
#include <pybind11/pybind11.h>

#include <chrono>
#include <functional>

#include "lincov/scenario/scenario.h"

namespace lincov::python {

/// How often the waiting thread looks at signals and progress: Ctrl-C is seen within this (plus
/// the scenario's longest stretch between two cancel checks).
inline constexpr std::chrono::milliseconds kPythonPoll{50};

/// Calls work(context) on a worker thread with context.threads = threads, context.cancel set
/// on an interrupt and context.progress queuing the calls for `progress` (a Python callable
/// (stage: str, done: int, total: int), or None), which is called on the calling thread.
/// Rethrows work's exception, or the Python exception that interrupted it.
void RunGuarded(int threads, const pybind11::object& progress,
                const std::function<void(const RunContext&)>& work);

}  // namespace lincov::python
