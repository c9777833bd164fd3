// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

// The pieces of the Python module truckmpc._core, one function per area (python/src/bind_*.cpp).
// Conventions: numpy arrays in and out (Eigen <-> numpy through pybind11/eigen.h), enums as the
// strings of the library's toString(), bad input as truckmpc.Error (a ValueError) carrying the
// library's std::invalid_argument message unchanged, and the GIL released around every
// simulation, controller step and QP solve.

#include <pybind11/pybind11.h>

#include <string>

namespace truckmpc::python {

namespace py = pybind11;

void bindQp(py::module_& m);
void bindVehicle(py::module_& m);
void bindController(py::module_& m);
void bindScenario(py::module_& m);
void bindExperiments(py::module_& m);

/// Sets the attributes of `self` named by the keyword arguments (constructors with keywords):
/// an unknown name is a truckmpc.Error naming it.
void setFromKwargs(py::object self, const py::kwargs& kwargs, const char* type_name);

/// Raises truckmpc.Error(message) (throws py::error_already_set).
[[noreturn]] void raiseError(const std::string& message);

}  // namespace truckmpc::python
