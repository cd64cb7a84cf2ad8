// Signal statistics: numpy arrays of any shape and strides in, one value per signal out.
// The binding only walks the array layout; the statistics live in gearcore/moments.hpp.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "gearcore/moments.hpp"
#include "gearcore/parallel.hpp"

namespace py = pybind11;
namespace sig = gearcore::signal;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

enum class Stat { mean, variance, std, rms, peak, peak_to_peak, crest_factor, skewness, kurtosis };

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

double stat_of(const sig::Moments& m, Stat s, double ddof) {
    switch (s) {
        case Stat::mean:
            return sig::mean(m);
        case Stat::variance:
            return sig::variance(m, ddof);
        case Stat::std:
            return sig::standard_deviation(m, ddof);
        case Stat::rms:
            return sig::rms(m);
        case Stat::peak:
            return sig::peak(m);
        case Stat::peak_to_peak:
            return sig::peak_to_peak(m);
        case Stat::crest_factor:
            return sig::crest_factor(m);
        case Stat::skewness:
            return sig::skewness(m);
        case Stat::kurtosis:
            return sig::kurtosis(m);
    }
    return 0.0;
}

// A scalar for a 1-D input, else an array of the outer shape.
py::object shaped(const std::vector<double>& values, const Layout& l) {
    if (l.outer_shape.empty()) return py::float_(values[0]);
    py::array_t<double> out(l.outer_shape);
    std::copy(values.begin(), values.end(), out.mutable_data());
    return std::move(out);
}

// Per-call flags the Python side turns into errors or warnings.
struct Flags {
    std::int64_t with_nan = 0;  // signals containing NaN
    std::int64_t constant = 0;  // constant signals (normalized moments undefined)
    std::int64_t all_nan = 0;   // signals with no samples left after omitting NaNs
};

Flags flags_of(const std::vector<sig::Moments>& ms) {
    Flags f;
    for (const auto& m : ms) {
        f.with_nan += m.nan_count > 0;
        f.constant += sig::is_constant(m);
        f.all_nan += m.count == 0;
    }
    return f;
}

py::tuple one_stat(const py::array& x, int axis, const std::string& name, bool omit, double ddof,
                   int threads) {
    static const std::pair<const char*, Stat> names[] = {{"mean", Stat::mean},
                                                         {"var", Stat::variance},
                                                         {"std", Stat::std},
                                                         {"rms", Stat::rms},
                                                         {"peak", Stat::peak},
                                                         {"peak_to_peak", Stat::peak_to_peak},
                                                         {"crest_factor", Stat::crest_factor},
                                                         {"skewness", Stat::skewness},
                                                         {"kurtosis", Stat::kurtosis}};
    Stat which = Stat::mean;
    bool found = false;
    for (const auto& [key, value] : names)
        if (name == key) which = value, found = true;
    if (!found) throw std::invalid_argument("unknown statistic '" + name + "'");
    require_float(x);
    const Layout l = layout_of(x, axis);
    const auto ms = reduce_all(x, l, omit, threads);
    std::vector<double> values(ms.size());
    for (std::size_t i = 0; i < ms.size(); ++i) values[i] = stat_of(ms[i], which, ddof);
    const Flags f = flags_of(ms);
    return py::make_tuple(shaped(values, l), f.with_nan, f.constant, f.all_nan);
}

py::tuple moments(const py::array& x, int axis, bool omit, int threads) {
    require_float(x);
    const Layout l = layout_of(x, axis);
    const auto ms = reduce_all(x, l, omit, threads);
    // The fields of gearcore.signal.Moments, in its order: count first (integers).
    using Field = double (*)(const sig::Moments&);
    static const Field fields[] = {
        sig::mean,
        [](const sig::Moments& m) { return sig::standard_deviation(m, 0.0); },
        sig::rms,
        [](const sig::Moments& m) { return m.count ? m.min : kNaN; },
        [](const sig::Moments& m) { return m.count ? m.max : kNaN; },
        sig::peak,
        sig::peak_to_peak,
        sig::crest_factor,
        sig::skewness,
        sig::kurtosis,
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
    const Flags f = flags_of(ms);
    return py::make_tuple(out, f.with_nan, f.constant, f.all_nan);
}

py::tuple standardized_moment(const py::array& x, int axis, int k, bool omit, int threads) {
    if (k < 1 || k > 64)
        throw std::invalid_argument("k must be an integer in 1..64, got " + std::to_string(k));
    require_float(x);
    const Layout l = layout_of(x, axis);
    const auto ms = reduce_all(x, l, omit, threads);
    std::vector<double> values(ms.size());
    {
        py::gil_scoped_release release;
        const bool f64 = x.itemsize() == 8;
        gearcore::parallel_for(
            static_cast<std::int64_t>(ms.size()),
            l.length * static_cast<std::int64_t>(ms.size()) < (1 << 18) ? 1 : threads,
            [&](std::int64_t i) {
                const auto& m = ms[static_cast<std::size_t>(i)];
                const auto off = l.offsets[static_cast<std::size_t>(i)];
                values[static_cast<std::size_t>(i)] =
                    f64 ? sig::standardized_moment(static_cast<const double*>(x.data()) + off,
                                                   l.length, l.stride, m, k, omit)
                        : sig::standardized_moment(static_cast<const float*>(x.data()) + off,
                                                   l.length, l.stride, m, k, omit);
            });
    }
    const Flags f = flags_of(ms);
    return py::make_tuple(shaped(values, l), f.with_nan, f.constant, f.all_nan);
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
