// The inner loops of the signal reductions. This file is compiled twice (see
// CMakeLists.txt): for the x86-64 baseline and for AVX2 + FMA, each into its own namespace
// named by GEARCORE_KERNEL_NS; moments.cpp picks one at run time. Everything here has
// internal linkage or lives in that namespace, so the two builds never mix.
#include "moments_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#ifndef GEARCORE_KERNEL_NS
#error "GEARCORE_KERNEL_NS must name the instruction-set variant"
#endif

namespace gearcore::signal::GEARCORE_KERNEL_NS {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Independent accumulators per sum: a single vector accumulator would make every
// iteration wait for the previous add (4 cycles); 16 lanes keep the FMA units busy.
constexpr int kLanes = 16;

// Sample i of a block, as double.
template <class T, bool Contiguous>
double sample(const T* x, std::int64_t i, std::int64_t stride) {
    return static_cast<double>(x[Contiguous ? i : i * stride]);
}

// The second pass over a block: sums of powers of d = x f - a (f = 1 unless Scaled),
// corrected to the exact block mean a + s1/n (the corrected two-pass algorithm: a need
// only be near the mean). Writes m's mean and central sums, in units of 1/f.
template <class T, bool Contiguous, bool OmitNan, bool Scaled>
void deviation_sums(const T* x, std::int64_t n, std::int64_t stride, double a, double f,
                    Moments& m) {
    const auto value = [&](std::int64_t i) {
        const double v = sample<T, Contiguous>(x, i, stride);
        return Scaled ? v * f : v;
    };
    double s1[kLanes] = {}, s2[kLanes] = {}, s3[kLanes] = {}, s4[kLanes] = {};
    std::int64_t i0 = 0;
    for (; i0 + kLanes <= n; i0 += kLanes) {
#pragma omp simd
        for (int j = 0; j < kLanes; ++j) {
            const double v = value(i0 + j);
            const double d = (OmitNan && v != v) ? 0.0 : v - a;
            const double d2 = d * d;
            s1[j] += d;
            s2[j] += d2;
            s3[j] += d2 * d;
            s4[j] += d2 * d2;
        }
    }
    const int tail = static_cast<int>(n - i0);  // shorter than kLanes
    for (int j = 0; j < tail; ++j) {
        const double v = value(i0 + j);
        const double d = (OmitNan && v != v) ? 0.0 : v - a;
        const double d2 = d * d;
        s1[0] += d;
        s2[0] += d2;
        s3[0] += d2 * d;
        s4[0] += d2 * d2;
    }
    double t1 = 0.0, t2 = 0.0, t3 = 0.0, t4 = 0.0;
    for (int j = 0; j < kLanes; ++j) t1 += s1[j], t2 += s2[j], t3 += s3[j], t4 += s4[j];
    const double cnt = static_cast<double>(m.count);
    const double e = t1 / cnt;
    m.mean = m.mean_scaled = a + e;
    m.m2 = std::max(t2 - cnt * e * e, 0.0);
    m.m3 = t3 - 3.0 * e * t2 + 2.0 * cnt * e * e * e;
    m.m4 = std::max(t4 - 4.0 * e * t3 + 6.0 * e * e * t2 - 3.0 * cnt * e * e * e * e, 0.0);
}

// A block whose values or deviations are outside the unscaled path's range: the second
// pass runs on its samples times 2^-j, j the exponent of the largest |x|, so that they
// lie within (-2, 2) and the deviations, at least half a unit in the last place of the
// largest (2^-54), within the range. The multiplication by a power of two is exact but
// for bits far below the spread; the central sums stay in that scale. Out of line:
// ordinary data never get here.
template <class T, bool Contiguous, bool OmitNan>
[[gnu::noinline]] void rescaled_block(const T* x, std::int64_t n, std::int64_t stride, double total,
                                      Moments& m) {
    // 2^-j as one factor: clamp to 2^1000 for denormal data, whose samples are then
    // multiples of 2^-74 at the finest, still within the range.
    const int j = std::max(std::ilogb(std::max(-m.min, m.max)), -1000);
    const double f = std::ldexp(1.0, -j);
    const double cnt = static_cast<double>(m.count);
    double a = total / cnt * f;  // the first pass's mean, scaled exactly, where it is finite
    if (!std::isfinite(total)) {
        // Values beyond ~2^1012: the sum overflowed. Sum the scaled samples instead.
        double sum[kLanes] = {};
        std::int64_t i0 = 0;
        for (; i0 + kLanes <= n; i0 += kLanes) {
#pragma omp simd
            for (int k = 0; k < kLanes; ++k) {
                const double v = sample<T, Contiguous>(x, i0 + k, stride) * f;
                sum[k] += (OmitNan && v != v) ? 0.0 : v;
            }
        }
        for (; i0 < n; ++i0) {
            const double v = sample<T, Contiguous>(x, i0, stride) * f;
            sum[0] += (OmitNan && v != v) ? 0.0 : v;
        }
        double s = 0.0;
        for (int k = 0; k < kLanes; ++k) s += sum[k];
        a = s / cnt;
    }
    deviation_sums<T, Contiguous, OmitNan, true>(x, n, stride, a, f, m);
    m.mean = std::ldexp(m.mean_scaled, j);  // one rounding, into the denormals if need be
    m.scale = j;
}

// One block, two passes: mean a, then the sums of powers of the deviations from it.
template <class T, bool Contiguous, bool OmitNan>
Moments block_moments(const T* x, std::int64_t n, std::int64_t stride) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    double sum[kLanes] = {}, lo[kLanes], hi[kLanes];
    std::int64_t nans[kLanes] = {};
    for (int j = 0; j < kLanes; ++j) lo[j] = kInf, hi[j] = -kInf;
    std::int64_t i0 = 0;
    for (; i0 + kLanes <= n; i0 += kLanes) {
#pragma omp simd
        for (int j = 0; j < kLanes; ++j) {
            const double v = sample<T, Contiguous>(x, i0 + j, stride);
            const bool is_nan = v != v;
            nans[j] += is_nan ? 1 : 0;
            if (OmitNan) {
                sum[j] += is_nan ? 0.0 : v;
                lo[j] = std::min(lo[j], is_nan ? lo[j] : v);
                hi[j] = std::max(hi[j], is_nan ? hi[j] : v);
            } else {
                sum[j] += v;
                lo[j] = std::min(lo[j], v);
                hi[j] = std::max(hi[j], v);
            }
        }
    }
    const int tail = static_cast<int>(n - i0);  // shorter than kLanes
    for (int j = 0; j < tail; ++j) {
        const double v = sample<T, Contiguous>(x, i0 + j, stride);
        if (v != v) {
            ++nans[0];
            if (OmitNan) continue;
        }
        sum[0] += v;
        lo[0] = std::min(lo[0], v);
        hi[0] = std::max(hi[0], v);
    }
    double total = 0.0, low = kInf, high = -kInf;
    std::int64_t nan_total = 0;
    for (int j = 0; j < kLanes; ++j) {
        total += sum[j];
        low = std::min(low, lo[j]);
        high = std::max(high, hi[j]);
        nan_total += nans[j];
    }
    Moments m;
    m.nan_count = nan_total;
    m.count = OmitNan ? n - nan_total : n;
    if (m.count == 0) return m;
    if (!OmitNan && nan_total > 0) {
        m.mean = m.mean_scaled = m.m2 = m.m3 = m.m4 = m.min = m.max = kNaN;
        return m;
    }
    m.min = low;
    m.max = high;
    const double a = total / static_cast<double>(m.count);
    if (low == high) {  // a constant block: no deviations to sum
        m.mean = m.mean_scaled = low;
        return m;
    }
    if (!(std::isfinite(low) && std::isfinite(high))) {  // inf in the data
        m.mean = m.mean_scaled = a;
        m.m2 = m.m3 = m.m4 = kNaN;
        return m;
    }
    if constexpr (std::is_same_v<T, double>) {
        // float data are always within range (|x| < 2^128, steps >= 2^-149).
        const double dev = std::max(high - a, a - low);  // the largest |x - a|
        if (!(std::max(-low, high) <= kMaxValue && dev <= kMaxDev && dev >= kMinDev)) {
            rescaled_block<T, Contiguous, OmitNan>(x, n, stride, total, m);
            return m;
        }
    }
    deviation_sums<T, Contiguous, OmitNan, false>(x, n, stride, a, 1.0, m);
    return m;
}

template <class T, bool Contiguous, bool OmitNan>
Moments reduce_span(const T* x, std::int64_t n, std::int64_t stride) {
    PairwiseMerger merger;
    std::int64_t start = 0;
    for (; start + kBlock <= n; start += kBlock)
        merger.push(block_moments<T, Contiguous, OmitNan>(x + start * stride, kBlock, stride), 0);
    if (start < n)
        merger.push(block_moments<T, Contiguous, OmitNan>(x + start * stride, n - start, stride),
                    -1);
    return merger.finish();
}

template <class T>
Moments reduce_dispatch(const T* x, std::int64_t n, std::int64_t stride, bool omit_nan) {
    if (stride == 1)
        return omit_nan ? reduce_span<T, true, true>(x, n, 1)
                        : reduce_span<T, true, false>(x, n, 1);
    return omit_nan ? reduce_span<T, false, true>(x, n, stride)
                    : reduce_span<T, false, false>(x, n, stride);
}

// f1 f2 = 2^-scale and center_s in units of 2^scale: the samples are scaled before the
// subtraction, so that x - center cannot overflow; two factors make 2^-scale
// representable for any scale (2^1074 is not one double).
template <class T>
double central_block(const T* x, std::int64_t n, std::int64_t step, double center_s, double f1,
                     double f2, int k, bool omit_nan, double* buf) {
#pragma omp simd
    for (std::int64_t i = 0; i < n; ++i) {
        const double v = static_cast<double>(x[i * step]);
        buf[i] = (omit_nan && v != v) ? 0.0 : v * f1 * f2 - center_s;
    }
    // buf <- buf^k by repeated squaring, applied to the whole block (vectorizes).
    double pw[kBlock];
    bool have = false;
    for (int bits = k; bits > 0; bits >>= 1) {
        if (bits & 1) {
            if (!have) {
#pragma omp simd
                for (std::int64_t i = 0; i < n; ++i) pw[i] = buf[i];
                have = true;
            } else {
#pragma omp simd
                for (std::int64_t i = 0; i < n; ++i) pw[i] *= buf[i];
            }
        }
        if (bits > 1) {
#pragma omp simd
            for (std::int64_t i = 0; i < n; ++i) buf[i] *= buf[i];
        }
    }
    double s = 0.0;
#pragma omp simd reduction(+ : s)
    for (std::int64_t i = 0; i < n; ++i) s += pw[i];
    return s;
}

template <class T>
double central_impl(const T* x, std::int64_t n, std::int64_t stride, double center, int k,
                    bool omit_nan, int scale) {
    const double f1 = std::ldexp(1.0, -scale / 2), f2 = std::ldexp(1.0, scale / 2 - scale);
    double buf[kBlock];
    double total = 0.0;
    std::int64_t counted = 0;
    for (std::int64_t start = 0; start < n; start += kBlock) {
        const std::int64_t len = std::min(kBlock, n - start);
        const T* p = x + start * stride;
        total += central_block(p, len, stride, center, f1, f2, k, omit_nan, buf);
        if (omit_nan) {
            std::int64_t nans = 0;
            for (std::int64_t i = 0; i < len; ++i) {
                const double v = static_cast<double>(p[i * stride]);
                nans += v != v ? 1 : 0;
            }
            counted += len - nans;
        } else {
            counted += len;
        }
    }
    return counted > 0 ? total / static_cast<double>(counted) : kNaN;
}

}  // namespace

Moments reduce(const double* x, std::int64_t n, std::int64_t stride, bool omit_nan) {
    return reduce_dispatch(x, n, stride, omit_nan);
}
Moments reduce(const float* x, std::int64_t n, std::int64_t stride, bool omit_nan) {
    return reduce_dispatch(x, n, stride, omit_nan);
}
double central_moment(const double* x, std::int64_t n, std::int64_t stride, double center, int k,
                      bool omit_nan, int scale) {
    return central_impl(x, n, stride, center, k, omit_nan, scale);
}
double central_moment(const float* x, std::int64_t n, std::int64_t stride, double center, int k,
                      bool omit_nan, int scale) {
    return central_impl(x, n, stride, center, k, omit_nan, scale);
}

}  // namespace gearcore::signal::GEARCORE_KERNEL_NS
