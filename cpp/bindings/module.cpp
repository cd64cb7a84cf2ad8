// gearcore._core: the pybind11 module. Only cpp/bindings/ knows about Python.
#include <pybind11/pybind11.h>

namespace py = pybind11;

void bind_model(py::module_& m);
void bind_simulate(py::module_& m);
void bind_linear(py::module_& m);
void bind_signal(py::module_& m);
void bind_sweep(py::module_& m);
void bind_queries(py::module_& m);

PYBIND11_MODULE(_core, m) {
    m.doc() = "gearcore C++ core: network model, CVODE integration, linearization";
    bind_model(m);
    bind_simulate(m);
    bind_linear(m);
    bind_signal(m);
    bind_sweep(m);
    bind_queries(m);
}
