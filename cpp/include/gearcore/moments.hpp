// Signal statistics: count, mean, central moment sums up to the fourth order, extremes.
//
// Numerically stable for large offsets and long signals: each cache-sized block is
// reduced in two passes (its mean first, then sums of powers of the deviations from
// it), and blocks are merged with the pairwise formulas of Chan, Golub & LeVeque (1979)
// and Pebay (2008, Sandia report SAND2008-6212). Raw power sums are never formed.
//
// Correct at every magnitude whose result is representable: where the deviations' powers
// would overflow or underflow (|x - mean| beyond 2^+-200, |x| beyond 2^1000, denormal
// data), a block's samples are scaled by a power of two first, which is exact, and the
// central sums are kept in that scale (Moments::scale), as BLAS nrm2 does for a norm.
// Ordinary signals never leave the unscaled path.
#pragma once

#include <cstdint>

namespace gearcore::signal {

// Reduction of one signal. m2..m4 are sums of ((x - mean) 2^-scale)^k over the counted
// samples: the true central sums are m_k 2^(k scale), which may not be representable
// although the statistics are (a variance of 1e400, an m4 of 1e608 for a kurtosis of 3).
// mean, min and max are unscaled; mean_scaled is the mean in units of 2^scale, the same
// as mean where scale is 0 and more precise where mean is denormal (what merges use).
struct Moments {
    std::int64_t count = 0;      // samples counted (NaNs excluded when omitted)
    std::int64_t nan_count = 0;  // NaN samples seen
    double mean = 0.0;
    double m2 = 0.0;
    double m3 = 0.0;
    double m4 = 0.0;
    double min = 0.0;
    double max = 0.0;
    int scale = 0;             // power of two of the deviations in m2..m4; 0 ordinarily
    double mean_scaled = 0.0;  // mean 2^-scale
};

// Merge the reductions of two disjoint parts of a signal.
Moments merge(const Moments& a, const Moments& b);

// Reduce n samples x[0], x[stride], ..., x[(n-1)*stride]. With omit_nan, NaN samples are
// skipped; otherwise they are counted in nan_count and make every statistic NaN.
// Double accumulation for float input.
Moments reduce(const double* x, std::int64_t n, std::int64_t stride, bool omit_nan);
Moments reduce(const float* x, std::int64_t n, std::int64_t stride, bool omit_nan);

// Batch: signal i is base[offsets[i] + j*stride], j < n. Work is split over `threads`
// threads (0 = hardware concurrency), across signals or, for few long signals, within
// them. out must hold num_signals entries.
void reduce_batch(const double* base, const std::int64_t* offsets, std::int64_t num_signals,
                  std::int64_t n, std::int64_t stride, bool omit_nan, int threads, Moments* out);
void reduce_batch(const float* base, const std::int64_t* offsets, std::int64_t num_signals,
                  std::int64_t n, std::int64_t stride, bool omit_nan, int threads, Moments* out);

// Mean of (x 2^-scale - center)^k over the non-NaN samples (k >= 1), for standardized
// moments of any order (M6A, M8A use k = 6, 8); center is in units of 2^scale (with scale
// 0: the mean of (x - center)^k). A second pass over the data, blocked like reduce. The
// samples are scaled before the subtraction (exact for a power of two), so neither the
// deviations nor their powers overflow where the scaled result is representable.
double central_moment(const double* x, std::int64_t n, std::int64_t stride, double center, int k,
                      bool omit_nan, int scale = 0);
double central_moment(const float* x, std::int64_t n, std::int64_t stride, double center, int k,
                      bool omit_nan, int scale = 0);

// mean((x - mean)^k) / std^k of the signal that m reduces (m = reduce(x, n, stride,
// omit_nan)); NaN where kurtosis is. Computed in a power-of-two scale chosen from the
// largest |x - mean|, so it is finite wherever the ratio is representable (k <= 64).
double standardized_moment(const double* x, std::int64_t n, std::int64_t stride, const Moments& m,
                           int k, bool omit_nan);
double standardized_moment(const float* x, std::int64_t n, std::int64_t stride, const Moments& m,
                           int k, bool omit_nan);

// The orders standardized_moment takes: throws std::invalid_argument naming k unless
// 1 <= k <= 64.
void require_moment_order(int k);

// Batch of standardized_moment: out[i] for signal i of reduce_batch's layout, with
// moments[i] its reduction. Spread over `threads` threads (0 = hardware concurrency) from
// ~2.5e5 samples in all. Throws as require_moment_order. out must hold num_signals entries.
void standardized_moment_batch(const double* base, const std::int64_t* offsets,
                               std::int64_t num_signals, std::int64_t n, std::int64_t stride,
                               const Moments* moments, int k, bool omit_nan, int threads,
                               double* out);
void standardized_moment_batch(const float* base, const std::int64_t* offsets,
                               std::int64_t num_signals, std::int64_t n, std::int64_t stride,
                               const Moments* moments, int k, bool omit_nan, int threads,
                               double* out);

// Statistics derived from a reduction. NaN where undefined: no samples, NaN samples under
// propagation, or a constant signal for the normalized moments (see is_constant).
bool is_constant(const Moments& m);
double mean(const Moments& m);
double variance(const Moments& m, double ddof = 0.0);
double standard_deviation(const Moments& m, double ddof = 0.0);  // not sqrt(variance): that
                                                                 // overflows first
double rms(const Moments& m);
double peak(const Moments& m);
double peak_to_peak(const Moments& m);
double crest_factor(const Moments& m);
double skewness(const Moments& m);  // biased (population) estimator, as scipy's default
double kurtosis(const Moments& m);  // Pearson: 3 for a Gaussian
double minimum(const Moments& m);   // of the counted samples; NaN for none
double maximum(const Moments& m);

// The statistics above by value, for callers that choose one at run time.
enum class Statistic {
    mean,
    variance,
    standard_deviation,
    rms,
    peak,
    peak_to_peak,
    crest_factor,
    skewness,
    kurtosis,
};
// ddof: variance and standard_deviation only.
double statistic(const Moments& m, Statistic s, double ddof = 0.0);

// What a batch's callers warn about or refuse, counted over its signals.
struct BatchFlags {
    std::int64_t with_nan = 0;  // signals containing NaN
    std::int64_t constant = 0;  // constant signals (is_constant: normalized moments undefined)
    std::int64_t empty = 0;     // signals with no samples counted (all NaN, omitted)
};
BatchFlags batch_flags(const Moments* moments, std::int64_t num_signals);

}  // namespace gearcore::signal
