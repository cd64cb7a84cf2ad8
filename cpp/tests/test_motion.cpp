#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "gearcore/motion.hpp"

using gearcore::Harmonic;

namespace {

// Independent reference: composite 8-point Gauss-Legendre of a(t)^2 in long double on
// panels short against every period (the integrand is entire: converges to rounding).
double reference_square_integral(const std::vector<Harmonic>& terms, double t0, double t1) {
    static const long double x[4] = {0.1834346424956498049394761L, 0.5255324099163289858177390L,
                                     0.7966664774136267395915539L, 0.9602898564975362316835609L};
    static const long double w[4] = {0.3626837833783619829651504L, 0.3137066458778872873379622L,
                                     0.2223810344533744705443560L, 0.1012285362903762591525314L};
    double w_max = 1.0;
    for (const Harmonic& h : terms) w_max = std::max(w_max, std::abs(h.omega));
    const long panels = std::max(16L, static_cast<long>(std::ceil((t1 - t0) * w_max / 0.5)));
    const long double width = (static_cast<long double>(t1) - t0) / panels;
    auto accel = [&](long double t) {
        long double a = 0;
        for (const Harmonic& h : terms)
            a -= h.amplitude * h.omega * h.omega * std::cos(h.omega * t + h.phase);
        return a;
    };
    long double sum = 0;
    for (long p = 0; p < panels; ++p) {
        const long double mid = t0 + (p + 0.5L) * width, half = 0.5L * width;
        for (int g = 0; g < 4; ++g) {
            const long double ap = accel(mid + x[g] * half), am = accel(mid - x[g] * half);
            sum += w[g] * half * (ap * ap + am * am);
        }
    }
    return static_cast<double>(sum);
}

}  // namespace

TEST_CASE("closed-form square integral of harmonic accelerations") {
    // Equal frequencies (zero difference frequency), nearly equal ones (difference
    // frequency 1e-4 rad/s: the sinc series on the short intervals, the directly taken
    // sine on the long ones), distinct ones, short and long intervals far from t = 0.
    const std::vector<Harmonic> terms = {{2 * M_PI * 7.0, 1e-3, 0.3},
                                         {2 * M_PI * 7.0, 4e-4, -1.1},
                                         {2 * M_PI * 7.0 + 1e-4, 2e-4, 0.7},
                                         {2 * M_PI * 31.0, 2e-5, 2.0}};
    const double intervals[][2] = {{0.0, 1e-6}, {0.013, 0.389}, {3.0, 3.0004}, {17.2, 25.9}};
    for (const auto& iv : intervals) {
        const double got = gearcore::harmonics_accel_square_integral(terms, iv[0], iv[1]);
        const double want = reference_square_integral(terms, iv[0], iv[1]);
        CAPTURE(iv[0]);
        CAPTURE(iv[1]);
        CHECK(got == doctest::Approx(want).epsilon(1e-11));
        CHECK(got > 0.0);
    }
    // A slow beat: two equal terms in anti-phase 3e-7 rad/s apart over 1000 s. Their sum
    // stays ~3e7 times smaller than either (its square integral against 500 b^2 each),
    // so rounding of order eps * (each term) must not reach it: sin(W dt / 2) of the
    // difference taken from products of the half-angles (~22 000 rad) fails this.
    const double w = 2 * M_PI * 7.0;
    const std::vector<Harmonic> beat = {{w, 1e-3, 0.2}, {w + 3e-7, 1e-3, 0.2 + M_PI}};
    CHECK(gearcore::harmonics_accel_square_integral(beat, 0.0, 1000.0) ==
          doctest::Approx(reference_square_integral(beat, 0.0, 1000.0)).epsilon(1e-6));
    CHECK(gearcore::harmonics_accel_square_integral(terms, 2.0, 2.0) == 0.0);
    CHECK(gearcore::harmonics_accel_square_integral({}, 0.0, 1.0) == 0.0);
    // One term over whole periods: (A w^2)^2 / 2 per second.
    const Harmonic one{2 * M_PI * 5.0, 1e-3, 0.4};
    const double b = one.amplitude * one.omega * one.omega;
    CHECK(gearcore::harmonics_accel_square_integral({one}, 0.1, 2.1) ==
          doctest::Approx(b * b).epsilon(1e-13));
}
