// The module's shared pieces (bridge.hpp) and its entry point.
#include "studies/python/bridge.hpp"

#include <chrono>
#include <exception>
#include <future>
#include <thread>

#include "db/database.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/input_file.hpp"

namespace beamride::python {

std::string to_json_text(const py::handle& object) {
  return py::module_::import("json").attr("dumps")(object).cast<std::string>();
}

nlohmann::json to_json(const py::handle& object, const std::string& source) {
  return studies::parse_json_text(to_json_text(object), source);
}

py::object from_json(const nlohmann::json& value) {
  return py::module_::import("json").attr("loads")(value.dump());
}

void run_interruptible(const std::function<void(const std::atomic<bool>& stop)>& work) {
  std::atomic<bool> stop{false};
  std::packaged_task<void()> task([&] { work(stop); });
  std::future<void> done = task.get_future();
  bool interrupted = false;
  {
    py::gil_scoped_release release;
    std::thread worker(std::move(task));
    while (done.wait_for(std::chrono::milliseconds(100)) != std::future_status::ready) {
      if (interrupted) continue;
      py::gil_scoped_acquire acquire;
      // Python's handlers run here, on the thread that holds the interpreter's main loop; the default
      // SIGINT handler raises KeyboardInterrupt.
      if (PyErr_CheckSignals() != 0) {
        interrupted = true;
        stop.store(true);
      }
    }
    worker.join();
  }
  if (interrupted) {
    // the error PyErr_CheckSignals set is still pending; whatever work ended with is dropped
    try {
      done.get();
    } catch (...) {
    }
    throw py::error_already_set();
  }
  done.get();
}

namespace {

PyObject* g_input_error = nullptr;

}  // namespace

void register_exceptions(py::module_& m) {
  g_input_error = PyErr_NewExceptionWithDoc(
      "beamride.InputError",
      "Bad input, as the command line's exit status 2: .issues lists each problem's JSON path, what was "
      "expected and what was found; .path is the first problem's path; nothing was written.",
      PyExc_ValueError, nullptr);
  m.add_object("InputError", py::handle(g_input_error));
  py::register_exception_translator([](std::exception_ptr p) {
    const auto raise = [](const studies::InputError& e) {
      py::list issues;
      for (const studies::InputIssue& i : e.issues())
        issues.append(
            py::dict(py::arg("path") = i.path, py::arg("expected") = i.expected, py::arg("found") = i.found));
      py::object err = py::reinterpret_borrow<py::object>(g_input_error)(e.what());
      err.attr("source") = e.source();
      err.attr("issues") = issues;
      err.attr("path") = e.issues().empty() ? std::string() : e.issues().front().path;
      PyErr_SetObject(g_input_error, err.ptr());
    };
    try {
      if (p) std::rethrow_exception(p);
    } catch (const studies::InputError& e) {
      raise(e);
    } catch (const db::BadDatabaseFile& e) {
      raise(studies::InputError("db", studies::InputIssue{"db", "a beamride results database", e.what()}));
    }
  });
}

}  // namespace beamride::python

PYBIND11_MODULE(_beamride, m) {
  using namespace beamride::python;
  m.doc() = "beamride's functions (docs/python.md); import the package beamride, which wraps them";
  register_exceptions(m);
  register_cases(m);
  register_study(m);
  register_results(m);
}
