// Batch runs for gearcore.sweep: many model variants on C++ worker threads.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <string>
#include <vector>

#include "enums.hpp"
#include "gearcore/batch.hpp"

namespace py = pybind11;
using gearcore::Batch;
using gearcore::Reducer;

namespace {

// A variant's per-state vectors: one list for all variants, one per variant, or none.
const std::vector<double>& pick(const std::vector<std::vector<double>>& lists, std::size_t i) {
    static const std::vector<double> none;
    if (lists.empty()) return none;
    return lists[lists.size() == 1 ? 0 : i];
}

bool is_keyboard_interrupt(const py::error_already_set& e) {
    return e.matches(PyExc_KeyboardInterrupt);
}

}  // namespace

void bind_sweep(py::module_& m) {
    py::class_<Reducer>(m, "Reducer")
        .def(py::init([](const std::string& kind, const std::string& target, py::object window,
                         double threshold, double scale) {
                 Reducer r;
                 r.kind = gearcore::bindings::parse_reducer_kind(kind);
                 r.target = target;
                 if (!window.is_none()) {
                     auto w = window.cast<std::pair<double, double>>();
                     r.whole_run = false;
                     r.t_from = w.first;
                     r.t_to = w.second;
                 }
                 r.threshold = threshold;
                 r.scale = scale;
                 return r;
             }),
             py::arg("kind"), py::arg("target"), py::arg("window") = py::none(),
             py::arg("threshold") = 0.0, py::arg("scale") = 1.0)
        .def_readonly("target", &Reducer::target)
        .def_readonly("scale", &Reducer::scale);

    m.attr("VARIANT_ERROR") = gearcore::kVariantError;

    // Runs every variant; returns column arrays (variant order). on_done(i, solution or
    // None) is called on this thread, with the GIL, as each variant finishes (completion
    // order), when given; kept solutions are handed to it and then released here.
    m.def(
        "run_batch",
        [](std::vector<gearcore::Model> models, const gearcore::SimulationOptions& options,
           const std::vector<Reducer>& reducers, const std::vector<std::vector<double>>& atol,
           py::object scales, int threads, std::vector<bool> keep, py::object on_done,
           double poll_interval) {
            const std::size_t n = models.size();
            if (!(atol.size() <= 1 || atol.size() == n))
                throw std::invalid_argument("run_batch: atol needs 0, 1 or n lists");
            // `models` was copied from the Python objects under the GIL: the workers own
            // their data, so nothing the caller does meanwhile can race with them.
            // Per-variant absolute tolerances replace options.atol variant by variant.
            std::vector<gearcore::SimulationOptions> per_options(atol.size() > 1 ? n : 1, options);
            if (!atol.empty())
                for (std::size_t i = 0; i < per_options.size(); ++i)
                    per_options[i].atol = pick(atol, i);
            std::vector<std::vector<Reducer>> per_variant{reducers};
            if (!scales.is_none()) {
                // Per-variant scales of the scaled reducers (the rattle gain depends on
                // each variant's inertia, radii and drag); NaN keeps the reducer's own.
                auto s =
                    scales.cast<py::array_t<double, py::array::c_style | py::array::forcecast>>();
                if (s.ndim() != 2 || static_cast<std::size_t>(s.shape(0)) != n ||
                    static_cast<std::size_t>(s.shape(1)) != reducers.size())
                    throw std::invalid_argument(
                        "run_batch: scales must have shape (variants, reducers)");
                auto v = s.unchecked<2>();
                per_variant.assign(n, reducers);
                for (std::size_t i = 0; i < n; ++i)
                    for (std::size_t j = 0; j < reducers.size(); ++j) {
                        const double x =
                            v(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(j));
                        if (!std::isnan(x)) per_variant[i][j].scale = x;
                    }
            }
            gearcore::BatchOptions bo;
            bo.threads = threads;
            bo.keep.assign(keep.begin(), keep.end());
            const bool callback = !on_done.is_none();
            // Kept solutions wait for this thread's callback: a few per worker at most.
            if (callback)
                bo.max_pending_solutions = gearcore::pending_solutions_for_consumer(threads, n);
            Batch batch(std::move(models), std::move(per_options), std::move(per_variant),
                        std::move(bo));

            bool interrupted = false;
            py::object error;  // a Python exception other than Ctrl-C, rethrown after the join
            std::vector<bool> reported(n, false);
            {
                // The whole batch runs without the GIL; it is taken back only to poll for
                // Ctrl-C every poll_interval and to hand finished variants to on_done.
                py::gil_scoped_release release;
                batch.start();
                for (;;) {
                    const long i = batch.next_finished(poll_interval);
                    if (i == Batch::kAllReported) break;
                    py::gil_scoped_acquire gil;
                    if (PyErr_CheckSignals() != 0) {
                        py::error_already_set e;
                        if (!is_keyboard_interrupt(e))
                            error = py::reinterpret_borrow<py::object>(e.value());
                        interrupted = true;
                        break;
                    }
                    if (i < 0) continue;
                    reported[static_cast<std::size_t>(i)] = true;
                    if (!callback) continue;
                    py::object sol = py::none();
                    if (auto kept = batch.take_solution(i)) sol = py::cast(std::move(*kept));
                    try {
                        on_done(i, sol);
                    } catch (py::error_already_set& e) {
                        if (!is_keyboard_interrupt(e))
                            error = py::reinterpret_borrow<py::object>(e.value());
                        interrupted = true;
                        reported[static_cast<std::size_t>(i)] = false;
                        break;
                    }
                }
                batch.cancel();  // no-op after a complete run
                batch.join();
            }
            if (error) {
                PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(error.ptr())), error.ptr());
                throw py::error_already_set();
            }

            const std::size_t r = batch.num_reducers();
            const auto rows = static_cast<py::ssize_t>(n);
            py::array_t<double> values(std::vector<py::ssize_t>{rows, static_cast<py::ssize_t>(r)});
            py::array_t<double> t_reached(rows), seconds(rows);
            py::array_t<long long> stats(std::vector<py::ssize_t>{
                rows, static_cast<py::ssize_t>(gearcore::kNumSolverStatsFields)});
            py::array_t<int> status(rows);
            py::array_t<bool> done(rows);
            py::list flags, messages;
            auto vv = values.mutable_unchecked<2>();
            auto sv = stats.mutable_unchecked<2>();
            for (std::size_t i = 0; i < n; ++i) {
                const gearcore::VariantResult& res = batch.result(i);
                // A variant counts as done once it was reported: after Ctrl-C, those
                // finished but not yet handed to on_done are left out with the rest.
                const bool ok = res.done && (reported[i] || !interrupted);
                done.mutable_at(i) = ok;
                status.mutable_at(i) = res.status;
                t_reached.mutable_at(i) = res.t_reached;
                seconds.mutable_at(i) = res.seconds;
                flags.append(res.flag_name);
                messages.append(res.message);
                const auto ii = static_cast<py::ssize_t>(i);
                for (std::size_t j = 0; j < r; ++j)
                    vv(ii, static_cast<py::ssize_t>(j)) = res.values[j];
                const gearcore::SolverStats& s = res.stats;
                for (std::size_t j = 0; j < gearcore::kNumSolverStatsFields; ++j)
                    sv(ii, static_cast<py::ssize_t>(j)) = s.*gearcore::kSolverStatsFields[j].member;
            }
            py::dict out;
            out["done"] = done;
            out["status"] = status;
            out["flag"] = flags;
            out["message"] = messages;
            out["t_reached"] = t_reached;
            out["seconds"] = seconds;
            out["stats"] = stats;
            out["values"] = values;
            out["interrupted"] = interrupted;
            return out;
        },
        py::arg("models"), py::arg("options"), py::arg("reducers"), py::kw_only(),
        py::arg("atol") = std::vector<std::vector<double>>{}, py::arg("scales") = py::none(),
        py::arg("threads") = 0, py::arg("keep") = std::vector<bool>{},
        py::arg("on_done") = py::none(), py::arg("poll_interval") = 0.05);
}
