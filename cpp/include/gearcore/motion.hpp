// Prescribed and nominal motions, loads in time: sums of harmonics.
#pragma once

#include <cmath>
#include <vector>

namespace gearcore {

// One term A*cos(omega*t + phase). omega in rad/s, phase in rad; the unit of A is
// the unit of the quantity it is added to (rad, m, N m, N).
struct Harmonic {
    double omega = 0.0;
    double amplitude = 0.0;
    double phase = 0.0;
};

// Value and first two time derivatives of a sum of harmonics.
struct HarmonicValue {
    double value = 0.0;
    double rate = 0.0;
    double accel = 0.0;
};

inline HarmonicValue evaluate_harmonics(const std::vector<Harmonic>& terms, double t) {
    HarmonicValue out;
    for (const Harmonic& h : terms) {
        const double arg = h.omega * t + h.phase;
        const double c = std::cos(arg);
        const double s = std::sin(arg);
        out.value += h.amplitude * c;
        out.rate -= h.amplitude * h.omega * s;
        out.accel -= h.amplitude * h.omega * h.omega * c;
    }
    return out;
}

// Integral over [t0, t1] of the square of the sum's second derivative, in closed form:
// a = sum b_k cos(theta_k), b_k = -A_k w_k^2, and cos x cos y = (cos(x-y) + cos(x+y)) / 2,
// each term integrated as  dt * cos(W t_mid + P) * sinc(W dt / 2)  (W = w_j -/+ w_k): no
// cancellation when W dt is small, and equal frequencies (W = 0) need no special case.
// The pair's cosines and sines come from products of each term's, so the cost is one
// sincos per term and interval plus products per pair; except sin(W dt / 2) of a small
// difference frequency, taken directly (from products of two large half-angles it would
// carry their absolute rounding, ~eps w dt, into a small number).
inline double harmonics_accel_square_integral(const std::vector<Harmonic>& terms, double t0,
                                              double t1) {
    const double dt = t1 - t0;
    const double mid = 0.5 * (t0 + t1);
    const size_t n = terms.size();
    // Per term: cos/sin of its angle at mid and of half its angle over the interval.
    std::vector<double> work(5 * n);
    double *c = work.data(), *s = c + n, *ch = s + n, *sh = ch + n, *b = sh + n;
    for (size_t j = 0; j < n; ++j) {
        const Harmonic& h = terms[j];
        c[j] = std::cos(h.omega * mid + h.phase);
        s[j] = std::sin(h.omega * mid + h.phase);
        ch[j] = std::cos(0.5 * h.omega * dt);
        sh[j] = std::sin(0.5 * h.omega * dt);
        b[j] = h.amplitude * h.omega * h.omega;
    }
    // dt * cos(W mid + P) * sin(x) / x with x = W dt / 2, sin(x) given.
    auto term = [dt](double w, double cos_at_mid, double sin_x) {
        const double x = 0.5 * w * dt;
        const double sinc = std::abs(x) < 1e-4 ? 1.0 - x * x / 6.0 : sin_x / x;
        return dt * cos_at_mid * sinc;
    };
    double sum = 0.0;
    for (size_t j = 0; j < n; ++j) {
        for (size_t k = 0; k < n; ++k) {
            const double w_diff = terms[j].omega - terms[k].omega;
            const double x_diff = 0.5 * w_diff * dt;
            const double diff =
                term(w_diff, c[j] * c[k] + s[j] * s[k],
                     std::abs(x_diff) < 1.0 ? std::sin(x_diff) : sh[j] * ch[k] - ch[j] * sh[k]);
            const double plus = term(terms[j].omega + terms[k].omega, c[j] * c[k] - s[j] * s[k],
                                     sh[j] * ch[k] + ch[j] * sh[k]);
            sum += 0.5 * b[j] * b[k] * (diff + plus);
        }
    }
    return sum;
}

inline double harmonics_value(const std::vector<Harmonic>& terms, double t) {
    double v = 0.0;
    for (const Harmonic& h : terms) v += h.amplitude * std::cos(h.omega * t + h.phase);
    return v;
}

// Nominal motion of a DOF: q_nom(t) = position + speed*t + acceleration*t^2/2.
// States are deviations from it, so it must be smooth and known in closed form.
struct NominalMotion {
    double position = 0.0;
    double speed = 0.0;
    double acceleration = 0.0;

    double at(double t) const { return position + t * (speed + 0.5 * acceleration * t); }
    double rate(double t) const { return speed + acceleration * t; }
};

}  // namespace gearcore
