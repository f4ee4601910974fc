// What every binding of the module shares: JSON between Python and nlohmann, the module's exceptions,
// and a long computation run with the GIL released that Ctrl-C stops (docs/python.md#interrupting).
#pragma once

#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <functional>
#include <string>

namespace beamride::python {

namespace py = pybind11;

// Python objects as JSON through Python's json module and the parser of the study files
// (studies/files/input_file.hpp): NaN and Infinity are reported at their path like a file's.
std::string to_json_text(const py::handle& object);
nlohmann::json to_json(const py::handle& object, const std::string& source);
py::object from_json(const nlohmann::json& value);

// Runs work(stop) on another thread while this one waits with the GIL released, checking for
// signals (PyErr_CheckSignals) ten times a second. A KeyboardInterrupt (or another exception a signal
// handler raises) sets stop, lets work finish and is raised then, whatever work returned or threw.
// Exceptions work throws are rethrown here (translated by pybind11's registered translators).
void run_interruptible(const std::function<void(const std::atomic<bool>& stop)>& work);

void register_exceptions(py::module_& m);
void register_cases(py::module_& m);
void register_study(py::module_& m);
void register_results(py::module_& m);

}  // namespace beamride::python
