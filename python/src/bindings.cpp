// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The Python module truckmpc._core (imported by python/truckmpc/__init__.py, docs/python.md).
#include <stdexcept>
#include <string>

#include "bindings.hpp"
#include "truckmpc/common/data_path.hpp"

namespace truckmpc::python {

namespace {

PyObject* g_error = nullptr;  // truckmpc.Error, created once at import

// The CLI prints an exception's message on one line (apps/truckmpc/main.cpp): the same here, so
// that str(error) is exactly what `truckmpc <command>` prints after "error: ".
std::string oneLine(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

}  // namespace

void raiseError(const std::string& message) {
  PyErr_SetString(g_error, message.c_str());
  throw py::error_already_set();
}

void setFromKwargs(py::object self, const py::kwargs& kwargs, const char* type_name) {
  for (const auto& item : kwargs) {
    const std::string key = py::str(item.first);
    if (!py::hasattr(self, key.c_str()) || key.rfind('_', 0) == 0) {
      raiseError(std::string(type_name) + ": unknown setting '" + key + "'");
    }
    self.attr(key.c_str()) = item.second;
  }
}

}  // namespace truckmpc::python

PYBIND11_MODULE(_core, m) {
  namespace py = pybind11;
  using namespace truckmpc::python;
  m.doc() = "truckmpc: MPC of an autonomous heavy truck (C++ core; see docs/python.md)";
  g_error = PyErr_NewException("truckmpc.Error", PyExc_ValueError, nullptr);
  m.attr("Error") = py::handle(g_error);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(g_error, oneLine(e.what()).c_str());
    } catch (const std::length_error& e) {
      // The CLI's wording for an input that needs too much memory.
      PyErr_SetString(PyExc_MemoryError,
                      ("an input needs too much memory (" + std::string(e.what()) + ")").c_str());
    } catch (const std::runtime_error& e) {
      // I/O: a file that cannot be written, a folder that cannot be created.
      PyErr_SetString(PyExc_OSError, oneLine(e.what()).c_str());
    }
  });
  m.def("data_path", &truckmpc::dataPath, py::arg("relative"),
        "The path of a shipped file (e.g. 'scenarios/turn.yaml'): $TRUCKMPC_DATA_DIR, the source "
        "tree, then the install prefix; `relative` unchanged when none holds it.");
  bindQp(m);
  bindVehicle(m);
  bindController(m);
  bindScenario(m);
  bindExperiments(m);
}
