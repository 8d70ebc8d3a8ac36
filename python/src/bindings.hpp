// fsmh Python module — the pieces of the extension `fsmh._core` (python/src/*.cpp).
// Host code (misra_notes D-01): pybind11, the standard library, exceptions for Python errors.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "fsmh/controllers.hpp"

namespace fsmh_py {

namespace py = pybind11;

/// Step API: Params, Setup, prepare, Perception/Object, Command/Explanation, Controller (bind_lib.cpp).
void bind_lib(py::module_& m);
/// Numpy layouts of Perception and Command and ControllerArray.step_many (bind_arrays.cpp).
void bind_arrays(py::module_& m);
/// Simulator: sweeps, grids, one case's trace (bind_sim.cpp).
void bind_sim(py::module_& m);

/// "fsm", "fsm-lc", ... -> Model; ValueError naming the allowed names otherwise.
fsmh::Model parse_model(const std::string& name, const char* who);
/// "jrc" or "paper" -> the set; ValueError otherwise.
fsmh::Params params_by_name(const std::string& name, const char* who);
/// prepare() or ValueError "<who>: parameter <field> ...".
fsmh::Setup prepare_or_raise(const fsmh::Params& params, const char* who);

}  // namespace fsmh_py
