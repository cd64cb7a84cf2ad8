#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "gearcore/moments.hpp"

namespace sig = gearcore::signal;

namespace {

// Reference: exact central moments by long-double two-pass, for comparison.
struct Reference {
    double mean, m2, m3, m4;
};

Reference reference(const std::vector<double>& x) {
    long double s = 0;
    for (double v : x) s += v;
    const long double mu = s / static_cast<long double>(x.size());
    long double m2 = 0, m3 = 0, m4 = 0;
    for (double v : x) {
        const long double d = v - mu;
        m2 += d * d;
        m3 += d * d * d;
        m4 += d * d * d * d;
    }
    return {static_cast<double>(mu), static_cast<double>(m2), static_cast<double>(m3),
            static_cast<double>(m4)};
}

std::vector<double> gaussian(std::size_t n, double offset, unsigned seed) {
    std::mt19937_64 gen(seed);
    std::normal_distribution<double> dist;
    std::vector<double> x(n);
    for (auto& v : x) v = offset + dist(gen);
    return x;
}

}  // namespace

TEST_CASE("reduce matches a long-double two-pass on ragged lengths and offsets") {
    for (std::size_t n : {1u, 2u, 15u, 17u, 2047u, 2048u, 2049u, 70001u}) {
        for (double offset : {0.0, 1e6, -1e9}) {
            const auto x = gaussian(n, offset, static_cast<unsigned>(n));
            const auto m = sig::reduce(x.data(), static_cast<std::int64_t>(n), 1, false);
            const auto r = reference(x);
            CHECK(m.count == static_cast<std::int64_t>(n));
            CHECK(m.mean == doctest::Approx(r.mean).epsilon(1e-15));
            if (n < 2) continue;
            // The deviations are O(1) while the data are O(offset): relative accuracy
            // of the central sums is ~eps*offset, hence the tolerance.
            const double tol = 1e-12 * std::max(1.0, std::fabs(offset));
            CHECK(m.m2 == doctest::Approx(r.m2).epsilon(tol));
            CHECK(m.m4 == doctest::Approx(r.m4).epsilon(tol));
            CHECK(m.m3 == doctest::Approx(r.m3).epsilon(tol).scale(std::sqrt(r.m2 * r.m4)));
        }
    }
}

TEST_CASE("merge of two halves equals the reduction of the whole") {
    const auto x = gaussian(5000, 3.0, 7);
    const auto a = sig::reduce(x.data(), 1234, 1, false);
    const auto b = sig::reduce(x.data() + 1234, 5000 - 1234, 1, false);
    const auto whole = sig::reduce(x.data(), 5000, 1, false);
    const auto m = sig::merge(a, b);
    CHECK(m.count == 5000);
    CHECK(m.mean == doctest::Approx(whole.mean).epsilon(1e-14));
    CHECK(m.m2 == doctest::Approx(whole.m2).epsilon(1e-13));
    CHECK(m.m3 == doctest::Approx(whole.m3).epsilon(1e-11));
    CHECK(m.m4 == doctest::Approx(whole.m4).epsilon(1e-13));
    CHECK(m.min == whole.min);
    CHECK(m.max == whole.max);
}

TEST_CASE("results are bit-identical for every thread count") {
    const std::int64_t n = 1000003;  // several chunks and a ragged tail
    const auto x = gaussian(static_cast<std::size_t>(n), 10.0, 3);
    const std::int64_t offset = 0;
    sig::Moments one, two, four;
    sig::reduce_batch(x.data(), &offset, 1, n, 1, false, 1, &one);
    sig::reduce_batch(x.data(), &offset, 1, n, 1, false, 2, &two);
    sig::reduce_batch(x.data(), &offset, 1, n, 1, false, 4, &four);
    const auto serial = sig::reduce(x.data(), n, 1, false);
    for (const auto* m : {&one, &two, &four}) {
        CHECK(m->mean == serial.mean);
        CHECK(m->m2 == serial.m2);
        CHECK(m->m3 == serial.m3);
        CHECK(m->m4 == serial.m4);
    }
}

TEST_CASE("strided and float input, closed forms for a sine") {
    const int n = 4000;  // 10 whole periods of 400 samples
    std::vector<float> xf(2 * n);
    for (int i = 0; i < n; ++i) {
        xf[2 * i] = static_cast<float>(std::sin(2.0 * M_PI * i / 400.0));
        xf[2 * i + 1] = 1e30f;  // never read: stride 2
    }
    const auto m = sig::reduce(xf.data(), n, 2, false);
    // float storage rounds the sine by ~6e-8; double accumulation adds nothing to that.
    CHECK(sig::rms(m) == doctest::Approx(std::sqrt(0.5)).epsilon(1e-7));
    CHECK(sig::kurtosis(m) == doctest::Approx(1.5).epsilon(1e-6));
    CHECK(sig::crest_factor(m) == doctest::Approx(std::sqrt(2.0)).epsilon(1e-6));
    CHECK(std::fabs(sig::skewness(m)) < 1e-6);
    const double m6 = sig::central_moment(xf.data(), n, 2, m.mean, 6, false);
    CHECK(m6 == doctest::Approx(5.0 / 16.0).epsilon(1e-6));  // mean of sin^6 = 5/16
}

TEST_CASE("NaN propagates or is omitted; constant signals are flagged") {
    std::vector<double> x = {1.0, 2.0, std::nan(""), 4.0};
    const auto p = sig::reduce(x.data(), 4, 1, false);
    CHECK(p.nan_count == 1);
    CHECK(std::isnan(sig::mean(p)));
    CHECK(std::isnan(sig::kurtosis(p)));
    const auto o = sig::reduce(x.data(), 4, 1, true);
    CHECK(o.count == 3);
    CHECK(sig::mean(o) == doctest::Approx(7.0 / 3.0));
    CHECK(o.max == 4.0);
    std::vector<double> c(5000, 0.1);
    const auto k = sig::reduce(c.data(), 5000, 1, false);
    CHECK(sig::is_constant(k));
    CHECK(sig::mean(k) == 0.1);
    CHECK(std::isnan(sig::kurtosis(k)));
    CHECK(sig::crest_factor(k) == doctest::Approx(1.0));
}

TEST_CASE("extreme magnitudes: overflow, underflow and denormals are scaled away") {
    // The long-double two-pass is the reference: its range (1e+-4932) holds 1e300^4 and
    // the denormals of double as normal numbers.
    if (std::numeric_limits<long double>::max_exponent < 4 * 1024) return;  // long double = double
    const std::vector<double> gauss = gaussian(5000, 0.0, 11);
    const double offset_and_spread[][2] = {
        {0.0, 1e300},      // every power of the deviations overflows
        {0.5e200, 1e200},  // m2 overflows
        {1e160, 1e152},    // offset 1e8 x the spread: m4 ~ 1e608
        {0.0, 1e-300},     // d^2 underflows
        {1e-310, 1e-312},  // denormal samples
    };
    for (const auto& os : offset_and_spread) {
        CAPTURE(os[0]);
        CAPTURE(os[1]);
        std::vector<double> x(gauss.size());
        for (std::size_t i = 0; i < x.size(); ++i) x[i] = os[0] + os[1] * gauss[i];
        const auto m = sig::reduce(x.data(), static_cast<std::int64_t>(x.size()), 1, false);
        // The reference in long double, the statistics from its sums.
        long double s = 0;
        for (double v : x) s += v;
        const long double n = static_cast<long double>(x.size()), mu = s / n;
        long double m2 = 0, m4 = 0, m8 = 0, sq = 0;
        for (double v : x) {
            const long double d = v - mu, d2 = d * d;
            m2 += d2, m4 += d2 * d2, m8 += d2 * d2 * d2 * d2, sq += static_cast<long double>(v) * v;
        }
        const double std_ref = static_cast<double>(std::sqrt(m2 / n));
        const double kurt_ref = static_cast<double>(n * m4 / (m2 * m2));
        const double m8_ref = static_cast<double>(n * n * n * m8 / (m2 * m2 * m2 * m2));
        const double rms_ref = static_cast<double>(std::sqrt(sq / n));
        CHECK_FALSE(sig::is_constant(m));
        // Relative 1e-13 (rounding of sums of 5000 terms) where the mean is not far above
        // the spread; at the offset of 1e8, the block means' rounding (1e-8 of the
        // spread) enters the merge: 1e-8 (measured 3e-10, as for the same data at ~1).
        // Denormal results (1e-312) are rounded to their grid step, 5e-324 ~ 5e-12 of them.
        const bool offset = os[0] / os[1] > 1e6;
        const double std_tol = offset ? 1e-8 : os[1] < 1e-308 ? 1e-10 : 1e-13;
        const double ratio_tol = offset ? 1e-6 : 1e-12;
        CHECK(sig::standard_deviation(m) == doctest::Approx(std_ref).epsilon(std_tol));
        CHECK(sig::rms(m) == doctest::Approx(rms_ref).epsilon(os[1] < 1e-308 ? 1e-12 : 1e-13));
        CHECK(sig::kurtosis(m) == doctest::Approx(kurt_ref).epsilon(ratio_tol));
        const auto len = static_cast<std::int64_t>(x.size());
        const double m8a = sig::standardized_moment(x.data(), len, 1, m, 8, false);
        CHECK(m8a == doctest::Approx(m8_ref).epsilon(ratio_tol));
        // Two parts merged equal the whole, however their scales differ.
        const auto a = sig::reduce(x.data(), 1234, 1, false);
        const auto b = sig::reduce(x.data() + 1234, len - 1234, 1, false);
        const auto ab = sig::merge(a, b);
        CHECK(sig::kurtosis(ab) == doctest::Approx(kurt_ref).epsilon(ratio_tol));
        CHECK(sig::standard_deviation(ab) == doctest::Approx(std_ref).epsilon(std_tol));
    }
    // The example, a constant signal at the edge of the range, and a signal whose
    // only spread is between two constant blocks of denormals.
    const std::vector<double> big(10, 1e200);
    const auto mb = sig::reduce(big.data(), 10, 1, false);
    CHECK(sig::rms(mb) == 1e200);
    CHECK(sig::is_constant(mb));
    const std::vector<double> edge(3000, -1.7e308);
    const auto me = sig::reduce(edge.data(), 3000, 1, false);
    CHECK(sig::mean(me) == -1.7e308);
    CHECK(sig::rms(me) == 1.7e308);
    std::vector<double> two(8192, 1e-310);
    std::fill(two.begin() + 4096, two.end(), 3e-310);
    const auto mt = sig::reduce(two.data(), 8192, 1, false);
    CHECK_FALSE(sig::is_constant(mt));
    CHECK(sig::kurtosis(mt) == doctest::Approx(1.0).epsilon(1e-14));
    CHECK(sig::standard_deviation(mt) == doctest::Approx(1e-310).epsilon(1e-10));
}

// The batch queries the bindings and other callers share (moments.hpp): a statistic by
// value, the flags of a batch, standardized moments of many signals.
TEST_CASE("statistic(m, s) is the statistic's own function, bit for bit") {
    const auto x = gaussian(3001, 5.0, 11);
    const auto m = sig::reduce(x.data(), 3001, 1, false);
    using S = sig::Statistic;
    auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
    CHECK(same(sig::statistic(m, S::mean), sig::mean(m)));
    CHECK(same(sig::statistic(m, S::variance, 1.0), sig::variance(m, 1.0)));
    CHECK(same(sig::statistic(m, S::standard_deviation, 1.0), sig::standard_deviation(m, 1.0)));
    CHECK(same(sig::statistic(m, S::standard_deviation), sig::standard_deviation(m, 0.0)));
    CHECK(same(sig::statistic(m, S::rms), sig::rms(m)));
    CHECK(same(sig::statistic(m, S::peak), sig::peak(m)));
    CHECK(same(sig::statistic(m, S::peak_to_peak), sig::peak_to_peak(m)));
    CHECK(same(sig::statistic(m, S::crest_factor), sig::crest_factor(m)));
    CHECK(same(sig::statistic(m, S::skewness), sig::skewness(m)));
    CHECK(same(sig::statistic(m, S::kurtosis), sig::kurtosis(m)));
    CHECK(sig::minimum(m) == *std::min_element(x.begin(), x.end()));
    CHECK(sig::maximum(m) == *std::max_element(x.begin(), x.end()));
}

TEST_CASE("batch flags count NaN, constant and empty signals; min and max of none are NaN") {
    const double nan = std::nan("");
    // Four signals of three samples: ordinary, with a NaN, constant, all NaN.
    const std::vector<double> x = {1.0, 2.0, 4.0, 1.0, nan, 3.0, 0.5, 0.5, 0.5, nan, nan, nan};
    const std::int64_t offsets[] = {0, 3, 6, 9};
    for (bool omit : {false, true}) {
        sig::Moments ms[4];
        sig::reduce_batch(x.data(), offsets, 4, 3, 1, omit, 1, ms);
        const sig::BatchFlags f = sig::batch_flags(ms, 4);
        CHECK(f.with_nan == 2);
        CHECK(f.constant == 1);
        CHECK(f.empty == (omit ? 1 : 0));
        CHECK(sig::minimum(ms[0]) == 1.0);
        CHECK(sig::maximum(ms[0]) == 4.0);
        if (omit) {
            CHECK(std::isnan(sig::minimum(ms[3])));
            CHECK(std::isnan(sig::maximum(ms[3])));
        }
    }
}

TEST_CASE("standardized_moment_batch: each signal's standardized_moment, any thread count") {
    // 3 signals of 100003 samples, interleaved (stride 3): above the threading threshold.
    const std::int64_t n = 100003;
    const auto flat = gaussian(static_cast<std::size_t>(3 * n), 2.0, 5);
    std::vector<float> flat32(flat.begin(), flat.end());
    const std::int64_t offsets[] = {0, 1, 2};
    for (int k : {1, 4, 6, 8}) {
        sig::Moments ms[3], ms32[3];
        sig::reduce_batch(flat.data(), offsets, 3, n, 3, false, 1, ms);
        sig::reduce_batch(flat32.data(), offsets, 3, n, 3, false, 1, ms32);
        for (int threads : {1, 2, 3}) {
            double out[3], out32[3];
            sig::standardized_moment_batch(flat.data(), offsets, 3, n, 3, ms, k, false, threads,
                                           out);
            sig::standardized_moment_batch(flat32.data(), offsets, 3, n, 3, ms32, k, false, threads,
                                           out32);
            for (int i = 0; i < 3; ++i) {
                CHECK(out[i] == sig::standardized_moment(flat.data() + i, n, 3, ms[i], k, false));
                CHECK(out32[i] ==
                      sig::standardized_moment(flat32.data() + i, n, 3, ms32[i], k, false));
            }
        }
    }
    double out = 0.0;
    sig::Moments m = sig::reduce(flat.data(), 10, 1, false);
    for (int k : {0, 65})
        CHECK_THROWS_WITH_AS(
            sig::standardized_moment_batch(flat.data(), offsets, 1, 10, 1, &m, k, false, 1, &out),
            ("k must be an integer in 1..64, got " + std::to_string(k)).c_str(),
            std::invalid_argument);
    CHECK_NOTHROW(sig::require_moment_order(64));
}
