// simulate() and the Solution it returns. Signals are exposed as read-only numpy views
// into the C++ Solution (no copy); the views keep the Solution alive.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstddef>
#include <stdexcept>
#include <utility>
#include <vector>

#include "gearcore/simulate.hpp"

namespace py = pybind11;
using gearcore::Solution;

namespace {

// A (channels, filled) view of a channel-major buffer with row stride `capacity`.
py::array channel_view(const Solution& sol, const std::vector<double>& data, size_t channels,
                       py::handle owner) {
    const auto rows = static_cast<py::ssize_t>(channels);
    const auto cols = static_cast<py::ssize_t>(sol.filled);
    py::array out(py::dtype::of<double>(), {rows, cols},
                  {static_cast<py::ssize_t>(sol.capacity * sizeof(double)),
                   static_cast<py::ssize_t>(sizeof(double))},
                  data.empty() ? nullptr : data.data(), owner);
    out.attr("flags").attr("writeable") = false;
    return out;
}

py::array time_view(const Solution& sol, py::handle owner) {
    py::array out(py::dtype::of<double>(), {static_cast<py::ssize_t>(sol.filled)},
                  {static_cast<py::ssize_t>(sizeof(double))}, sol.t.data(), owner);
    out.attr("flags").attr("writeable") = false;
    return out;
}

// STATS_FIELDS: the names of kSolverStatsFields, in order.
py::tuple stats_fields() {
    py::tuple names(gearcore::kNumSolverStatsFields);
    for (std::size_t i = 0; i < gearcore::kNumSolverStatsFields; ++i)
        names[i] = gearcore::kSolverStatsFields[i].name;
    return names;
}

// gearcore::SimulationOptions as a class with named, settable fields and a keyword-only
// constructor. The interrupt callback is not exposed: simulate() installs its own.
void bind_options(py::module_& m) {
    using gearcore::Method;
    using gearcore::SimulationOptions;
    py::enum_<Method>(m, "Method").value("bdf", Method::bdf).value("adams", Method::adams);

    const SimulationOptions defaults;
    py::class_<SimulationOptions>(m, "SimulationOptions")
        .def(py::init([](double t0, double t_end, double dt, double rtol, std::vector<double> atol,
                         Method method, double max_step, long max_steps,
                         std::vector<double> initial_state, long max_window_events,
                         double event_window, bool exact_rms) {
                 SimulationOptions o;
                 o.t0 = t0;
                 o.t_end = t_end;
                 o.dt = dt;
                 o.rtol = rtol;
                 o.atol = std::move(atol);
                 o.method = method;
                 o.max_step = max_step;
                 o.max_steps = max_steps;
                 o.initial_state = std::move(initial_state);
                 o.max_window_events = max_window_events;
                 o.event_window = event_window;
                 o.exact_rms = exact_rms;
                 return o;
             }),
             py::kw_only(), py::arg("t0") = defaults.t0, py::arg("t_end") = defaults.t_end,
             py::arg("dt") = defaults.dt, py::arg("rtol") = defaults.rtol,
             py::arg("atol") = defaults.atol, py::arg("method") = defaults.method,
             py::arg("max_step") = defaults.max_step, py::arg("max_steps") = defaults.max_steps,
             py::arg("initial_state") = defaults.initial_state,
             py::arg("max_window_events") = defaults.max_window_events,
             py::arg("event_window") = defaults.event_window,
             py::arg("exact_rms") = defaults.exact_rms)
        .def_readwrite("t0", &SimulationOptions::t0)
        .def_readwrite("t_end", &SimulationOptions::t_end)
        .def_readwrite("dt", &SimulationOptions::dt)
        .def_readwrite("rtol", &SimulationOptions::rtol)
        .def_readwrite("atol", &SimulationOptions::atol)
        .def_readwrite("method", &SimulationOptions::method)
        .def_readwrite("max_step", &SimulationOptions::max_step)
        .def_readwrite("max_steps", &SimulationOptions::max_steps)
        .def_readwrite("initial_state", &SimulationOptions::initial_state)
        .def_readwrite("max_window_events", &SimulationOptions::max_window_events)
        .def_readwrite("event_window", &SimulationOptions::event_window)
        .def_readwrite("exact_rms", &SimulationOptions::exact_rms)
        // Pickled with its fields, so a sweep's options travel to executor processes.
        .def(py::pickle(
            [](const SimulationOptions& o) {
                return py::make_tuple(
                    o.t0, o.t_end, o.dt, o.rtol, o.atol, static_cast<int>(o.method), o.max_step,
                    o.max_steps, o.initial_state, o.max_window_events, o.event_window, o.exact_rms);
            },
            [](const py::tuple& t) {
                if (t.size() != 12) throw std::runtime_error("SimulationOptions: bad pickle state");
                SimulationOptions o;
                o.t0 = t[0].cast<double>();
                o.t_end = t[1].cast<double>();
                o.dt = t[2].cast<double>();
                o.rtol = t[3].cast<double>();
                o.atol = t[4].cast<std::vector<double>>();
                o.method = static_cast<Method>(t[5].cast<int>());
                o.max_step = t[6].cast<double>();
                o.max_steps = t[7].cast<long>();
                o.initial_state = t[8].cast<std::vector<double>>();
                o.max_window_events = t[9].cast<long>();
                o.event_window = t[10].cast<double>();
                o.exact_rms = t[11].cast<bool>();
                return o;
            }));
}

}  // namespace

void bind_simulate(py::module_& m) {
    py::class_<gearcore::SolverStats>(m, "SolverStats")
        .def("as_dict", [](const gearcore::SolverStats& s) {
            py::dict d;
            for (const auto& field : gearcore::kSolverStatsFields) d[field.name] = s.*field.member;
            return d;
        });
    m.attr("STATS_FIELDS") = stats_fields();

    bind_options(m);

    py::class_<gearcore::Event>(m, "Event")
        .def_readonly("t", &gearcore::Event::t)
        .def_readonly("element", &gearcore::Event::element)
        .def_readonly("from_mode", &gearcore::Event::from_mode)
        .def_readonly("to_mode", &gearcore::Event::to_mode)
        .def_readonly("rate", &gearcore::Event::rate);

    py::class_<Solution>(m, "Solution")
        .def_readonly("dof_names", &Solution::dof_names)
        .def_readonly("element_names", &Solution::element_names)
        .def_readonly("prescribed", &Solution::prescribed)
        .def_readonly("status", &Solution::status)
        .def_readonly("flag_name", &Solution::flag_name)
        .def_readonly("message", &Solution::message)
        .def_readonly("t_reached", &Solution::t_reached)
        .def_readonly("final_state", &Solution::final_state)
        .def_readonly("stats", &Solution::stats)
        .def_readonly("filled", &Solution::filled)
        .def_readonly("capacity", &Solution::capacity)
        .def_property_readonly("t",
                               [](py::object self) {
                                   const auto& s = self.cast<const Solution&>();
                                   return time_view(s, self);
                               })
        .def_property_readonly("position",
                               [](py::object self) {
                                   const auto& s = self.cast<const Solution&>();
                                   return channel_view(s, s.position, s.dof_names.size(), self);
                               })
        .def_property_readonly("velocity",
                               [](py::object self) {
                                   const auto& s = self.cast<const Solution&>();
                                   return channel_view(s, s.velocity, s.dof_names.size(), self);
                               })
        .def_property_readonly("acceleration",
                               [](py::object self) {
                                   const auto& s = self.cast<const Solution&>();
                                   return channel_view(s, s.acceleration, s.dof_names.size(), self);
                               })
        .def_readonly("exact_rms", &Solution::exact_rms)
        .def_property_readonly("acceleration_square_integral",
                               [](py::object self) {
                                   const auto& s = self.cast<const Solution&>();
                                   return channel_view(s, s.acceleration_square_integral,
                                                       s.dof_names.size(), self);
                               })
        .def_property_readonly("reaction",
                               [](py::object self) {
                                   const auto& s = self.cast<const Solution&>();
                                   return channel_view(s, s.reaction, s.dof_names.size(), self);
                               })
        .def_property_readonly(
            "mode",
            [](py::object self) {
                const auto& s = self.cast<const Solution&>();
                const auto rows = static_cast<py::ssize_t>(s.element_names.size());
                py::array out(py::dtype::of<signed char>(),
                              {rows, static_cast<py::ssize_t>(s.filled)},
                              {static_cast<py::ssize_t>(s.capacity), static_cast<py::ssize_t>(1)},
                              s.mode.empty() ? nullptr : s.mode.data(), self);
                out.attr("flags").attr("writeable") = false;
                return out;
            })
        .def_property_readonly("event_table",
                               [](const Solution& s) {
                                   // Columns as arrays: cheap to hand to pandas.
                                   const size_t n = s.events.size();
                                   py::array_t<double> t(n), rate(n);
                                   py::array_t<int> element(n), from(n), to(n);
                                   for (size_t i = 0; i < n; ++i) {
                                       t.mutable_at(i) = s.events[i].t;
                                       rate.mutable_at(i) = s.events[i].rate;
                                       element.mutable_at(i) = s.events[i].element;
                                       from.mutable_at(i) = s.events[i].from_mode;
                                       to.mutable_at(i) = s.events[i].to_mode;
                                   }
                                   py::dict d;
                                   d["t"] = t;
                                   d["element"] = element;
                                   d["from_mode"] = from;
                                   d["to_mode"] = to;
                                   d["rate"] = rate;
                                   return d;
                               })
        .def_property_readonly("force", [](py::object self) {
            const auto& s = self.cast<const Solution&>();
            return channel_view(s, s.force, s.element_names.size(), self);
        });

    m.attr("INTERRUPTED") = gearcore::kInterrupted;

    m.def(
        "simulate",
        [](const gearcore::Model& model, const gearcore::SimulationOptions& options) {
            gearcore::SimulationOptions opt = options;
            // Ctrl-C: poll Python's signal handlers now and then, holding the GIL briefly.
            opt.interrupted = [](double /*t*/) {
                py::gil_scoped_acquire gil;
                return PyErr_CheckSignals() != 0;
            };
            const gearcore::Model snapshot(model);  // copied under the GIL: no race with edits
            Solution sol;
            {
                // The integration is pure C++ on data owned by this call: other Python
                // threads (and other simulations) run meanwhile.
                py::gil_scoped_release release;
                sol = gearcore::simulate(snapshot, opt);
            }
            if (sol.status == gearcore::kInterrupted) {
                if (PyErr_Occurred()) throw py::error_already_set();
                PyErr_SetNone(PyExc_KeyboardInterrupt);
                throw py::error_already_set();
            }
            return sol;
        },
        py::arg("model"), py::arg("options"));
}
