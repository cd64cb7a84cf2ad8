// gearcore.sample_window: the one rule for the samples a time window covers.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <tuple>

#include "gearcore/window.hpp"

namespace py = pybind11;
using gearcore::SampleWindow;
using gearcore::WindowStatus;

namespace {

const char* status_name(WindowStatus s) {
    switch (s) {
        case WindowStatus::ok: return "ok";
        case WindowStatus::outside: return "outside";
        case WindowStatus::too_few: return "too_few";
    }
    return "ok";
}

std::tuple<long, long, std::string> result(const SampleWindow& w) {
    return {w.first, w.last, status_name(w.status)};
}

}  // namespace

void bind_window(py::module_& m) {
    m.def(
        "sample_window",
        [](py::array_t<double, py::array::c_style | py::array::forcecast> t, double t_from,
           double t_to) {
            const auto view = t.unchecked<1>();
            const double* data = view.data(0);
            return result(gearcore::sample_window([data](long i) { return data[i]; },
                                                  static_cast<long>(view.shape(0)), t_from, t_to));
        },
        py::arg("t"), py::arg("t_from"), py::arg("t_to"));
    m.def(
        "sample_window_uniform",
        [](double t0, double dt, long n, double t_last, double t_from, double t_to) {
            return result(gearcore::sample_window(gearcore::UniformGrid{t0, dt, n, t_last}, n,
                                                  t_from, t_to));
        },
        py::arg("t0"), py::arg("dt"), py::arg("n"), py::arg("t_last"), py::arg("t_from"),
        py::arg("t_to"));
}
