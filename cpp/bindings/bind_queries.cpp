// The solution and model queries every caller shares, each computed once in the core: the
// samples a time window covers, the exact RMS, the rattle arithmetic, the drag at the
// nominal speeds, deviation states, the output's size.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "gearcore/model.hpp"
#include "gearcore/rattle.hpp"
#include "gearcore/solution.hpp"
#include "gearcore/window.hpp"

namespace py = pybind11;
using gearcore::SampleWindow;
using gearcore::WindowStatus;

namespace {

const char* status_name(WindowStatus s) {
    switch (s) {
        case WindowStatus::ok:
            return "ok";
        case WindowStatus::outside:
            return "outside";
        case WindowStatus::too_few:
            return "too_few";
    }
    return "ok";
}

std::tuple<long, long, std::string> result(const SampleWindow& w) {
    return {w.first, w.last, status_name(w.status)};
}

}  // namespace

void bind_queries(py::module_& m) {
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
            return result(
                gearcore::sample_window(gearcore::UniformGrid{t0, dt, n, t_last}, n, t_from, t_to));
        },
        py::arg("t0"), py::arg("dt"), py::arg("n"), py::arg("t_last"), py::arg("t_from"),
        py::arg("t_to"));
    m.def(
        "exact_rms",
        [](py::array_t<double, py::array::c_style | py::array::forcecast> square_integral,
           py::array_t<double, py::array::c_style | py::array::forcecast> t, long first,
           long last) {
            const auto cum = square_integral.unchecked<1>();
            const auto times = t.unchecked<1>();
            if (cum.shape(0) != times.shape(0))
                throw std::invalid_argument("exact_rms: square_integral and t differ in length");
            return gearcore::exact_rms(cum.data(0), times.data(0),
                                       static_cast<long>(times.shape(0)), first, last);
        },
        py::arg("square_integral"), py::arg("t"), py::arg("first"), py::arg("last"));
    m.def("rattle_gain", &gearcore::rattle_gain, py::arg("loose_inertia"),
          py::arg("driving_radius"), py::arg("drag_torque"), py::arg("loose_radius"));
    m.def("rattle_level", &gearcore::rattle_level, py::arg("beta_rms"));
    m.def("rattle_index", &gearcore::rattle_index, py::arg("loose_rms"), py::arg("reference_rms"));
    m.def(
        "contact_summary",
        [](py::array_t<double, py::array::c_style | py::array::forcecast> t,
           py::array_t<int, py::array::c_style | py::array::forcecast> element,
           py::array_t<int, py::array::c_style | py::array::forcecast> to_mode,
           py::array_t<double, py::array::c_style | py::array::forcecast> rate, int which,
           int mode_at_start, double t_from, double t_to, double threshold) {
            const auto n = static_cast<long>(t.size());
            if (element.size() != n || to_mode.size() != n || rate.size() != n)
                throw std::invalid_argument("contact_summary: the event arrays differ in length");
            const gearcore::ContactSummary c =
                gearcore::contact_summary(t.data(), element.data(), to_mode.data(), rate.data(), n,
                                          which, mode_at_start, t_from, t_to, threshold);
            return std::make_tuple(c.impacts, c.free_time, c.span, c.approach_speed_sum,
                                   c.approach_speed_square_sum);
        },
        py::arg("t"), py::arg("element"), py::arg("to_mode"), py::arg("rate"), py::arg("which"),
        py::arg("mode_at_start"), py::arg("t_from"), py::arg("t_to"), py::arg("threshold"));
    m.def(
        "contact_effective_mass",
        [](const gearcore::Model& model, const std::string& element) {
            return gearcore::contact_effective_mass(model, model.element_index(element));
        },
        py::arg("model"), py::arg("element"));
    m.def(
        "nominal_drag_torque",
        [](const gearcore::Model& model, const std::string& dof) {
            return gearcore::nominal_drag_torque(model, model.dof_index(dof));
        },
        py::arg("model"), py::arg("dof"));
    m.def("nominal_drag_power", &gearcore::nominal_drag_power, py::arg("model"));
    m.def(
        "output_bytes_per_sample",
        [](const gearcore::Model& model) {
            return gearcore::output_bytes_per_sample(model.dofs().size(), model.elements().size());
        },
        py::arg("model"));
    m.def("initial_deviation_state", &gearcore::initial_deviation_state, py::arg("model"),
          py::arg("t0"));
    m.def(
        "deviation_states",
        [](const gearcore::Model& model, py::array_t<double, py::array::forcecast> t,
           py::array_t<double, py::array::forcecast> position,
           py::array_t<double, py::array::forcecast> velocity) {
            // position, velocity: (free DOFs, samples), absolute; out: (samples, 2 free),
            // each row a deviation state.
            const auto n = static_cast<py::ssize_t>(model.num_free());
            if (t.ndim() != 1 || position.ndim() != 2 || velocity.ndim() != 2 ||
                position.shape(0) != n || velocity.shape(0) != n ||
                position.shape(1) != t.shape(0) || velocity.shape(1) != t.shape(0))
                throw std::invalid_argument(
                    "deviation_states: position and velocity must have shape (free DOFs, "
                    "samples) and t (samples,)");
            const auto tt = t.unchecked<1>();
            const auto p = position.unchecked<2>();
            const auto v = velocity.unchecked<2>();
            const py::ssize_t samples = tt.shape(0);
            py::array_t<double> out(std::vector<py::ssize_t>{samples, 2 * n});
            auto o = out.mutable_unchecked<2>();
            for (py::ssize_t k = 0; k < samples; ++k) {
                for (py::ssize_t i = 0; i < n; ++i) {
                    o(k, i) = p(i, k);
                    o(k, n + i) = v(i, k);
                }
                gearcore::subtract_nominal_motion(model, tt(k), o.mutable_data(k, 0));
            }
            return out;
        },
        py::arg("model"), py::arg("t"), py::arg("position"), py::arg("velocity"));
}
