#include "gearcore/moments.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "moments_kernel.hpp"
#include "parallel.hpp"

namespace gearcore::signal {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The AVX2 + FMA kernels where the processor has them (checked once), else the baseline.
// The wheel stays portable without -march=native.
bool use_avx2() {
#if defined(GEARCORE_HAVE_AVX2_KERNELS)
    static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    return yes;
#else
    return false;
#endif
}

template <class T>
Moments reduce_any(const T* x, std::int64_t n, std::int64_t stride, bool omit_nan) {
    return use_avx2() ? kernel_avx2::reduce(x, n, stride, omit_nan)
                      : kernel_base::reduce(x, n, stride, omit_nan);
}

template <class T>
double central_any(const T* x, std::int64_t n, std::int64_t stride, double center, int k,
                   bool omit_nan, int scale) {
    return use_avx2() ? kernel_avx2::central_moment(x, n, stride, center, k, omit_nan, scale)
                      : kernel_base::central_moment(x, n, stride, center, k, omit_nan, scale);
}

// The chunks of one signal as parallel tasks; merged in order so that the tree matches
// the serial one.
template <class T>
void reduce_batch_impl(const T* base, const std::int64_t* offsets, std::int64_t num_signals,
                       std::int64_t n, std::int64_t stride, bool omit_nan, int threads,
                       Moments* out) {
    const int workers = resolve_threads(threads, num_signals * ((n + kChunk - 1) / kChunk));
    // A thread start and join costs ~50 us here, the reduction ~0.5 ns a sample: split a
    // signal only from ~1e6 samples, spread a batch only from ~2.5e5 samples in all.
    const bool split = workers > 1 && num_signals < workers && n >= 16 * kChunk;
    if (!split) {
        const int t = num_signals * n < 4 * kChunk ? 1 : threads;
        parallel_for(num_signals, t, [&](std::int64_t i) {
            out[i] = reduce_any(base + offsets[i], n, stride, omit_nan);
        });
        return;
    }
    const std::int64_t chunks = (n + kChunk - 1) / kChunk;
    std::vector<Moments> parts(static_cast<std::size_t>(num_signals * chunks));
    parallel_for(num_signals * chunks, threads, [&](std::int64_t task) {
        const std::int64_t i = task / chunks;
        const std::int64_t c = task % chunks;
        const std::int64_t first = c * kChunk;
        const std::int64_t len = std::min(kChunk, n - first);
        parts[static_cast<std::size_t>(task)] =
            reduce_any(base + offsets[i] + first * stride, len, stride, omit_nan);
    });
    for (std::int64_t i = 0; i < num_signals; ++i) {
        PairwiseMerger merger;
        for (std::int64_t c = 0; c < chunks; ++c) {
            const bool full = (c + 1) * kChunk <= n;
            merger.push(parts[static_cast<std::size_t>(i * chunks + c)], full ? kChunkLevel : -1);
        }
        out[i] = merger.finish();
    }
}

}  // namespace

void PairwiseMerger::push(Moments m, int level) {
    while (size_ > 0 && levels_[size_ - 1] == level) {
        m = merge(stack_[size_ - 1], m);
        --size_;
        ++level;
    }
    stack_[size_] = m;
    levels_[size_] = level;
    ++size_;
}

Moments PairwiseMerger::finish() {
    if (size_ == 0) return {};
    Moments acc = stack_[--size_];
    while (size_ > 0) acc = merge(stack_[--size_], acc);
    return acc;
}

namespace {

// The pairwise update of Chan et al. and Pebay: a and b in one scale, delta = b.mean -
// a.mean in it too. Writes m's central sums and returns the merged mean in that scale.
double combine(const Moments& a, const Moments& b, double a_mean, double delta, Moments& m) {
    const double na = static_cast<double>(a.count);
    const double nb = static_cast<double>(b.count);
    const double n = na + nb;
    if (delta == 0.0) {
        m.m2 = a.m2 + b.m2;
        m.m3 = a.m3 + b.m3;
        m.m4 = a.m4 + b.m4;
        return a_mean;
    }
    const double dn = delta / n;
    const double t = delta * dn * na * nb;  // delta^2 na nb / n
    m.m2 = a.m2 + b.m2 + t;
    m.m3 = a.m3 + b.m3 + t * dn * (na - nb) + 3.0 * dn * (na * b.m2 - nb * a.m2);
    m.m4 = a.m4 + b.m4 + t * dn * dn * (na * na - na * nb + nb * nb) +
           6.0 * dn * dn * (na * na * b.m2 + nb * nb * a.m2) + 4.0 * dn * (na * b.m3 - nb * a.m3);
    return a_mean + dn * nb;
}

// x's mean and central sums moved from its scale to the scale e (coarser, or any for a
// constant part): times 2^(k (x.scale - e)), exact or an underflow of what is negligible
// beside the other part.
void rescale(Moments& x, int e) {
    const int d = x.scale - e;
    x.mean_scaled = std::ldexp(x.mean_scaled, d);
    x.m2 = std::ldexp(x.m2, 2 * d);
    x.m3 = std::ldexp(x.m3, 3 * d);
    x.m4 = std::ldexp(x.m4, 4 * d);
    x.scale = e;
}

}  // namespace

Moments merge(const Moments& a, const Moments& b) {
    if (a.count == 0) {
        Moments m = b;
        m.nan_count += a.nan_count;
        return m;
    }
    if (b.count == 0) {
        Moments m = a;
        m.nan_count += b.nan_count;
        return m;
    }
    Moments m;
    m.count = a.count + b.count;
    m.nan_count = a.nan_count + b.nan_count;
    m.min = std::min(a.min, b.min);
    m.max = std::max(a.max, b.max);
    if (std::isnan(a.mean) || std::isnan(b.mean)) {
        m.mean = m.mean_scaled = m.m2 = m.m3 = m.m4 = kNaN;
        m.min = m.max = kNaN;
        return m;
    }
    if (std::isinf(a.mean) || std::isinf(b.mean)) {
        // inf in the data: the mean is that inf (NaN for both signs), no central sums. Not
        // through the update, whose inf - inf would make the mean NaN in one order only.
        m.mean = m.mean_scaled = a.mean + b.mean;
        m.m2 = m.m3 = m.m4 = kNaN;
        return m;
    }
    const double delta = b.mean - a.mean;
    const double ad = std::fabs(delta);
    // Ordinary signals: both parts unscaled and the means' difference within the range
    // whose powers are safe. A tiny delta only matters when it is the only spread (two
    // constant parts).
    if (a.scale == 0 && b.scale == 0 && ad <= kMaxDev &&
        (ad >= kMinDev || delta == 0.0 || a.m2 != 0.0 || b.m2 != 0.0)) {
        m.mean = m.mean_scaled = combine(a, b, a.mean, delta, m);
        return m;
    }
    // Extreme parts. The common scale is the coarser of the parts' (a constant part, all
    // of whose m_k are 0, has none), raised to delta's exponent when the means differ by
    // more than 2^200 in it. delta is first taken in units of the larger mean's exponent
    // jm: b.mean - a.mean itself overflows for means near +-DBL_MAX.
    const bool spread_a = a.m2 != 0.0, spread_b = b.m2 != 0.0;
    constexpr int kNone = std::numeric_limits<int>::min();
    int e = spread_a && spread_b ? std::max(a.scale, b.scale)
            : spread_a           ? a.scale
            : spread_b           ? b.scale
                                 : kNone;
    const auto exponent = [](const Moments& x) {
        return x.mean_scaled == 0.0 ? kNone : std::ilogb(x.mean_scaled) + x.scale;
    };
    const int jm = std::max(exponent(a), exponent(b));
    if (jm != kNone) {
        const double delta_m =
            std::ldexp(b.mean_scaled, b.scale - jm) - std::ldexp(a.mean_scaled, a.scale - jm);
        if (delta_m != 0.0) {
            const int de = std::ilogb(delta_m) + jm;
            if (e == kNone || de > e + kDevExponent) e = de;
        }
    }
    if (e == kNone) {  // two constant parts with the same mean
        m.mean = a.mean;
        m.mean_scaled = a.mean_scaled;
        m.scale = a.scale;
        return m;
    }
    Moments as = a, bs = b;
    rescale(as, e);
    rescale(bs, e);
    m.mean_scaled = combine(as, bs, as.mean_scaled, bs.mean_scaled - as.mean_scaled, m);
    m.mean = std::ldexp(m.mean_scaled, e);
    m.scale = e;
    return m;
}

Moments reduce(const double* x, std::int64_t n, std::int64_t stride, bool omit_nan) {
    return reduce_any(x, n, stride, omit_nan);
}
Moments reduce(const float* x, std::int64_t n, std::int64_t stride, bool omit_nan) {
    return reduce_any(x, n, stride, omit_nan);
}

void reduce_batch(const double* base, const std::int64_t* offsets, std::int64_t num_signals,
                  std::int64_t n, std::int64_t stride, bool omit_nan, int threads, Moments* out) {
    reduce_batch_impl(base, offsets, num_signals, n, stride, omit_nan, threads, out);
}
void reduce_batch(const float* base, const std::int64_t* offsets, std::int64_t num_signals,
                  std::int64_t n, std::int64_t stride, bool omit_nan, int threads, Moments* out) {
    reduce_batch_impl(base, offsets, num_signals, n, stride, omit_nan, threads, out);
}

double central_moment(const double* x, std::int64_t n, std::int64_t stride, double center, int k,
                      bool omit_nan, int scale) {
    return central_any(x, n, stride, center, k, omit_nan, scale);
}
double central_moment(const float* x, std::int64_t n, std::int64_t stride, double center, int k,
                      bool omit_nan, int scale) {
    return central_any(x, n, stride, center, k, omit_nan, scale);
}

namespace {

template <class T>
double standardized_impl(const T* x, std::int64_t n, std::int64_t stride, const Moments& m, int k,
                         bool omit_nan) {
    if (m.count == 0 || !std::isfinite(m.mean) || is_constant(m)) return kNaN;
    // The scale: the exponent of the largest |x - mean|, so that the scaled deviations
    // lie within (-2, 2) and their k-th powers (k <= 64) summed over n < 2^63 samples
    // stay finite; halves first, as max - mean can overflow where their halves do not.
    const double half_dev = std::max(0.5 * m.max - 0.5 * m.mean, 0.5 * m.mean - 0.5 * m.min);
    const int s = std::ilogb(half_dev) + 1;
    const double mk =
        central_any(x, n, stride, std::ldexp(m.mean_scaled, m.scale - s), k, omit_nan, s);
    // The variance in that scale is >= ~1/(4n) (the largest deviation alone), <= 4. Its
    // power k/2 taken as f^(k/2) 2^(e k/2) with var = f 2^e, e even: f^(k/2) within
    // 2^+-32 cannot over- or underflow on its own, and the exponent is applied exactly.
    const double var = std::ldexp(m.m2 / static_cast<double>(m.count), 2 * (m.scale - s));
    int e = 0;
    double f = std::frexp(var, &e);
    if (e % 2 != 0) f *= 2.0, --e;
    return std::ldexp(mk / std::pow(f, 0.5 * k), -(e / 2) * k);
}

// The RMS in units of 2^c, c the larger of the mean's exponent and the deviations' scale
// (hypot-style): sqrt(mean^2 + m2/n), neither square over- or underflowing. c = 0 and
// the plain formula for ordinary signals.
double scaled_rms(const Moments& m, int& c) {
    c = 0;
    const double n = static_cast<double>(m.count);
    const double am = std::fabs(m.mean);
    if ((m.scale == 0 && (am == 0.0 || (am >= 0x1p-500 && am <= 0x1p500))) ||
        !std::isfinite(m.mean))
        return std::sqrt(m.mean * m.mean + m.m2 / n);
    // c from the mean's exponent, or the deviations' scale if larger (a constant part has
    // m2 = 0 and no scale of its own).
    if (m.mean_scaled == 0.0) {
        c = m.scale;
    } else {
        const int em = std::ilogb(m.mean_scaled) + m.scale;
        c = m.m2 == 0.0 ? em : std::max(em, m.scale);
    }
    const double u = std::ldexp(m.mean_scaled, m.scale - c);
    return std::sqrt(u * u + std::ldexp(m.m2 / n, 2 * (m.scale - c)));
}

}  // namespace

double standardized_moment(const double* x, std::int64_t n, std::int64_t stride, const Moments& m,
                           int k, bool omit_nan) {
    return standardized_impl(x, n, stride, m, k, omit_nan);
}
double standardized_moment(const float* x, std::int64_t n, std::int64_t stride, const Moments& m,
                           int k, bool omit_nan) {
    return standardized_impl(x, n, stride, m, k, omit_nan);
}

void require_moment_order(int k) {
    if (k < 1 || k > 64)
        throw std::invalid_argument("k must be an integer in 1..64, got " + std::to_string(k));
}

namespace {

template <class T>
void standardized_batch_impl(const T* base, const std::int64_t* offsets, std::int64_t num_signals,
                             std::int64_t n, std::int64_t stride, const Moments* moments, int k,
                             bool omit_nan, int threads, double* out) {
    require_moment_order(k);
    // A second pass over every signal; threads only where it is long enough to pay for
    // their start (~50 us each).
    parallel_for(num_signals, n * num_signals < (1 << 18) ? 1 : threads, [&](std::int64_t i) {
        out[i] = standardized_moment(base + offsets[i], n, stride, moments[i], k, omit_nan);
    });
}

}  // namespace

void standardized_moment_batch(const double* base, const std::int64_t* offsets,
                               std::int64_t num_signals, std::int64_t n, std::int64_t stride,
                               const Moments* moments, int k, bool omit_nan, int threads,
                               double* out) {
    standardized_batch_impl(base, offsets, num_signals, n, stride, moments, k, omit_nan, threads,
                            out);
}
void standardized_moment_batch(const float* base, const std::int64_t* offsets,
                               std::int64_t num_signals, std::int64_t n, std::int64_t stride,
                               const Moments* moments, int k, bool omit_nan, int threads,
                               double* out) {
    standardized_batch_impl(base, offsets, num_signals, n, stride, moments, k, omit_nan, threads,
                            out);
}

bool is_constant(const Moments& m) {
    if (m.count == 0 || std::isnan(m.mean)) return false;
    if (m.min == m.max) return true;
    // Variation at the rounding level of the mean is no variation (cf. scipy.stats): the
    // standard deviation against 4 eps |mean|, relative, both in the deviations' scale,
    // where neither square overflows. tiny^2 underflows only for a mean far below the
    // spread: not constant, rightly.
    const double tiny = 4.0 * std::numeric_limits<double>::epsilon() * std::fabs(m.mean_scaled);
    return m.m2 / static_cast<double>(m.count) <= tiny * tiny;
}

double mean(const Moments& m) { return m.count > 0 ? m.mean : kNaN; }

double variance(const Moments& m, double ddof) {
    const double dof = static_cast<double>(m.count) - ddof;
    if (m.count == 0 || dof <= 0.0) return kNaN;
    return std::ldexp(m.m2 / dof, 2 * m.scale);
}

double standard_deviation(const Moments& m, double ddof) {
    const double dof = static_cast<double>(m.count) - ddof;
    if (m.count == 0 || dof <= 0.0) return kNaN;
    return std::ldexp(std::sqrt(m.m2 / dof), m.scale);
}

double rms(const Moments& m) {
    if (m.count == 0) return kNaN;
    // The mean square, from the mean and the central second moment (no power sums).
    int c = 0;
    const double r = scaled_rms(m, c);
    return std::ldexp(r, c);
}

double peak(const Moments& m) {
    if (m.count == 0 || std::isnan(m.mean)) return kNaN;
    return std::max(std::fabs(m.min), std::fabs(m.max));
}

double peak_to_peak(const Moments& m) {
    if (m.count == 0 || std::isnan(m.mean)) return kNaN;
    return m.max - m.min;
}

double crest_factor(const Moments& m) {
    if (m.count == 0) return kNaN;
    // Both in the RMS's scale: an RMS that underflows (denormal data) or overflows has a
    // representable ratio to the peak.
    int c = 0;
    const double r = scaled_rms(m, c);
    if (!(r > 0.0) || !std::isfinite(r)) return kNaN;
    return std::ldexp(peak(m), -c) / r;
}

double skewness(const Moments& m) {
    if (m.count == 0 || std::isnan(m.mean) || is_constant(m)) return kNaN;
    const double n = static_cast<double>(m.count);
    const double var = m.m2 / n;
    return (m.m3 / n) / (var * std::sqrt(var));
}

double kurtosis(const Moments& m) {
    if (m.count == 0 || std::isnan(m.mean) || is_constant(m)) return kNaN;
    const double n = static_cast<double>(m.count);
    const double var = m.m2 / n;
    return (m.m4 / n) / (var * var);
}

double minimum(const Moments& m) { return m.count ? m.min : kNaN; }
double maximum(const Moments& m) { return m.count ? m.max : kNaN; }

double statistic(const Moments& m, Statistic s, double ddof) {
    switch (s) {
        case Statistic::mean:
            return mean(m);
        case Statistic::variance:
            return variance(m, ddof);
        case Statistic::standard_deviation:
            return standard_deviation(m, ddof);
        case Statistic::rms:
            return rms(m);
        case Statistic::peak:
            return peak(m);
        case Statistic::peak_to_peak:
            return peak_to_peak(m);
        case Statistic::crest_factor:
            return crest_factor(m);
        case Statistic::skewness:
            return skewness(m);
        case Statistic::kurtosis:
            return kurtosis(m);
    }
    return kNaN;
}

BatchFlags batch_flags(const Moments* moments, std::int64_t num_signals) {
    BatchFlags f;
    for (std::int64_t i = 0; i < num_signals; ++i) {
        const Moments& m = moments[i];
        f.with_nan += m.nan_count > 0;
        f.constant += is_constant(m);
        f.empty += m.count == 0;
    }
    return f;
}

}  // namespace gearcore::signal
