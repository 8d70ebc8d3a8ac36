// fsmh Python module — the extension fsmh._core (the package fsmh wraps it: python/fsmh/).
#include "bindings.hpp"

#ifndef FSMH_VERSION_STRING
#error "FSMH_VERSION_STRING comes from the project version (python/CMakeLists.txt)"
#endif

PYBIND11_MODULE(_core, m) {
    m.doc() = "fsmh's C++ core: the controllers of lib/ and the simulator of sim_host/ (use the package fsmh)";
    m.attr("__version__") = FSMH_VERSION_STRING;
    m.attr("SCALAR_BITS") = 8U * sizeof(fsmh::real_t);
    fsmh_py::bind_lib(m);
    fsmh_py::bind_arrays(m);
    fsmh_py::bind_sim(m);
}
