// Signal statistics: numpy arrays of any shape and strides in, one value per signal out.
// The binding only walks the array layout and converts; the statistics, their batches
// and the flags counted over them live in gearcore/moments.hpp.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "enums.hpp"
#include "gearcore/moments.hpp"

namespace py = pybind11;
namespace sig = gearcore::signal;

namespace {

// The signals of an array along `axis`: element offsets of their first samples, their
// length and the stride between samples, in elements.
struct Layout {
    std::vector<std::int64_t> offsets;
    std::vector<py::ssize_t> outer_shape;
    std::int64_t length = 0;
    std::int64_t stride = 0;
};

Layout layout_of(const py::array& x, int axis) {
    const int ndim = static_cast<int>(x.ndim());
    if (ndim == 0) throw std::invalid_argument("x must have at least one dimension, got a scalar");
    const int a = axis < 0 ? axis + ndim : axis;
    if (a < 0 || a >= ndim)
        throw std::invalid_argument("axis " + std::to_string(axis) +
                                    " is out of bounds for an array of dimension " +
                                    std::to_string(ndim));
    const auto item = static_cast<std::int64_t>(x.itemsize());
    Layout out;
    std::vector<std::int64_t> shape, strides;
    for (int d = 0; d < ndim; ++d) {
        const auto s = static_cast<std::int64_t>(x.strides(d));
        if (s % item != 0) throw std::invalid_argument("x has strides that are not whole elements");
        if (d == a) {
            out.length = static_cast<std::int64_t>(x.shape(d));
            out.stride = s / item;
        } else {
            shape.push_back(static_cast<std::int64_t>(x.shape(d)));
            strides.push_back(s / item);
            out.outer_shape.push_back(x.shape(d));
        }
    }
    if (out.length == 0)
        throw std::invalid_argument("x is empty along axis " + std::to_string(axis));
    std::int64_t count = 1;
    for (auto s : shape) count *= s;
    out.offsets.resize(static_cast<std::size_t>(count));
    // Walk the outer index in C order, like an odometer.
    std::vector<std::int64_t> index(shape.size(), 0);
    std::int64_t offset = 0;
    for (std::int64_t i = 0; i < count; ++i) {
        out.offsets[static_cast<std::size_t>(i)] = offset;
        for (std::size_t d = shape.size(); d-- > 0;) {
            if (++index[d] < shape[d]) {
                offset += strides[d];
                break;
            }
            offset -= strides[d] * (shape[d] - 1);
            index[d] = 0;
        }
    }
    return out;
}

std::vector<sig::Moments> reduce_all(const py::array& x, const Layout& l, bool omit, int threads) {
    std::vector<sig::Moments> out(l.offsets.size());
    const auto n_signals = static_cast<std::int64_t>(l.offsets.size());
    py::gil_scoped_release release;
    if (x.itemsize() == 8) {
        sig::reduce_batch(static_cast<const double*>(x.data()), l.offsets.data(), n_signals,
                          l.length, l.stride, omit, threads, out.data());
    } else {
        sig::reduce_batch(static_cast<const float*>(x.data()), l.offsets.data(), n_signals,
                          l.length, l.stride, omit, threads, out.data());
    }
    return out;
}

void require_float(const py::array& x) {
    const auto kind = x.dtype().kind();
    const auto size = x.itemsize();
    if (kind != 'f' || (size != 4 && size != 8) || !x.dtype().attr("isnative").cast<bool>())
        throw std::invalid_argument("x must be a native float32 or float64 array");
}

// A scalar for a 1-D input, else an array of the outer shape.
py::object shaped(const std::vector<double>& values, const Layout& l) {
    if (l.outer_shape.empty()) return py::float_(values[0]);
    py::array_t<double> out(l.outer_shape);
    std::copy(values.begin(), values.end(), out.mutable_data());
    return std::move(out);
}

// Per call, the flags the Python side turns into errors or warnings, after the values.
py::tuple with_flags(py::object values, const std::vector<sig::Moments>& ms) {
    const sig::BatchFlags f = sig::batch_flags(ms.data(), static_cast<std::int64_t>(ms.size()));
    return py::make_tuple(std::move(values), f.with_nan, f.constant, f.empty);
}

py::tuple one_stat(const py::array& x, int axis, const std::string& name, bool omit, double ddof,
                   int threads) {
    const sig::Statistic which = gearcore::bindings::parse_statistic(name);
    require_float(x);
    const Layout l = layout_of(x, axis);
    const auto ms = reduce_all(x, l, omit, threads);
    std::vector<double> values(ms.size());
    for (std::size_t i = 0; i < ms.size(); ++i) values[i] = sig::statistic(ms[i], which, ddof);
    return with_flags(shaped(values, l), ms);
}

py::tuple moments(const py::array& x, int axis, bool omit, int threads) {
    require_float(x);
    const Layout l = layout_of(x, axis);
    const auto ms = reduce_all(x, l, omit, threads);
    // The fields of gearcore.signal.Moments, in its order: count first (integers).
    using Field = double (*)(const sig::Moments&);
    static const Field fields[] = {
        sig::mean,         [](const sig::Moments& m) { return sig::standard_deviation(m, 0.0); },
        sig::rms,          sig::minimum,
        sig::maximum,      sig::peak,
        sig::peak_to_peak, sig::crest_factor,
        sig::skewness,     sig::kurtosis,
    };
    constexpr std::size_t kFields = sizeof(fields) / sizeof(fields[0]);
    py::tuple out(kFields + 1);
    if (l.outer_shape.empty()) {
        out[0] = py::int_(ms[0].count);
        for (std::size_t j = 0; j < kFields; ++j) out[j + 1] = py::float_(fields[j](ms[0]));
    } else {
        py::array_t<std::int64_t> counts(l.outer_shape);
        for (std::size_t i = 0; i < ms.size(); ++i) counts.mutable_data()[i] = ms[i].count;
        out[0] = counts;
        for (std::size_t j = 0; j < kFields; ++j) {
            py::array_t<double> column(l.outer_shape);
            for (std::size_t i = 0; i < ms.size(); ++i) column.mutable_data()[i] = fields[j](ms[i]);
            out[j + 1] = column;
        }
    }
    return with_flags(std::move(out), ms);
}

py::tuple standardized_moment(const py::array& x, int axis, int k, bool omit, int threads) {
    sig::require_moment_order(k);  // before the array's checks, as always
    require_float(x);
    const Layout l = layout_of(x, axis);
    const auto ms = reduce_all(x, l, omit, threads);
    std::vector<double> values(ms.size());
    {
        py::gil_scoped_release release;  // a second pass over the data, on C++ threads
        const auto n = static_cast<std::int64_t>(ms.size());
        if (x.itemsize() == 8)
            sig::standardized_moment_batch(static_cast<const double*>(x.data()), l.offsets.data(),
                                           n, l.length, l.stride, ms.data(), k, omit, threads,
                                           values.data());
        else
            sig::standardized_moment_batch(static_cast<const float*>(x.data()), l.offsets.data(), n,
                                           l.length, l.stride, ms.data(), k, omit, threads,
                                           values.data());
    }
    return with_flags(shaped(values, l), ms);
}

}  // namespace

void bind_signal(py::module_& m) {
    m.def(
        "signal_stat", &one_stat, py::arg("x"), py::arg("axis"), py::arg("name"), py::arg("omit"),
        py::arg("ddof"), py::arg("threads"),
        "One statistic per signal along axis; returns (values, n_with_nan, n_constant, n_empty).");
    m.def("signal_moments", &moments, py::arg("x"), py::arg("axis"), py::arg("omit"),
          py::arg("threads"));
    m.def("signal_standardized_moment", &standardized_moment, py::arg("x"), py::arg("axis"),
          py::arg("k"), py::arg("omit"), py::arg("threads"));
}
