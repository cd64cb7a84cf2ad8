// Linearization at rest and natural frequencies.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "gearcore/linearization.hpp"
#include "gearcore/simulate.hpp"

namespace py = pybind11;

void bind_linear(py::module_& m) {
    m.def(
        "linearize_at_rest",
        [](const gearcore::Model& model) {
            const gearcore::LinearMatrices lin = gearcore::linearize_at_rest(model);
            py::dict out;
            out["mass"] = lin.mass;
            out["stiffness"] = lin.stiffness;
            out["damping"] = lin.damping;
            out["free_dofs"] = lin.free_dofs;
            out["rigid_body_modes"] = lin.rigid_body_modes;
            return out;
        },
        py::arg("model"));
    m.def("natural_frequencies", &gearcore::natural_frequencies, py::arg("model"));
    m.def("default_max_step", &gearcore::default_max_step, py::arg("model"));
    m.def("default_absolute_tolerances", &gearcore::default_absolute_tolerances, py::arg("model"),
          py::arg("rtol"));
}
