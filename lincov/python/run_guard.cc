#include "lincov/python/run_guard.h"

#include <atomic>
#include <exception>
#include <future>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

namespace py = pybind11;

namespace lincov::python {
namespace {

/// Progress calls made on the computing threads, delivered later on the Python thread.
class ProgressQueue {
 public:
  void Push(std::string_view stage, long long done, long long total) {
    const std::lock_guard<std::mutex> lock(mutex_);
    calls_.emplace_back(std::string(stage), done, total);
  }
  /// Calls `callback` for every queued call, in order. Needs the GIL.
  void Deliver(const py::object& callback) {
    std::vector<std::tuple<std::string, long long, long long>> calls;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      calls.swap(calls_);
    }
    for (const auto& [stage, done, total] : calls) callback(stage, done, total);
  }

 private:
  std::mutex mutex_;
  std::vector<std::tuple<std::string, long long, long long>> calls_;
};

}  // namespace

void RunGuarded(int threads, const py::object& progress,
                const std::function<void(const RunContext&)>& work) {
  std::atomic<bool> cancel{false};
  ProgressQueue queue;
  RunContext context;
  context.threads = threads;
  context.cancel = &cancel;
  if (!progress.is_none()) {
    context.progress = [&queue](std::string_view stage, long long done, long long total) {
      queue.Push(stage, done, total);
    };
  }
  std::exception_ptr error;
  std::promise<void> finished;
  std::future<void> ready = finished.get_future();
  std::thread worker([&] {
    try {
      work(context);
    } catch (...) {
      error = std::current_exception();
    }
    finished.set_value();
  });
  std::optional<py::error_already_set> python_error;  // what stopped the run, if anything
  bool done = false;
  while (!done) {
    {
      const py::gil_scoped_release release;
      done = ready.wait_for(kPythonPoll) == std::future_status::ready;
    }
    if (python_error) continue;  // cancelled: wait for the worker to stop
    try {
      if (!progress.is_none()) queue.Deliver(progress);
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    } catch (py::error_already_set& e) {
      python_error.emplace(std::move(e));
      cancel.store(true);
    }
  }
  worker.join();
  // An error of the worker after the interrupt is a consequence of it (exit_status.h).
  if (python_error) throw *python_error;
  if (error) std::rethrow_exception(error);
}

}  // namespace lincov::python
