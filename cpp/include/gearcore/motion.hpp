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
// a = sum b_k cos(theta_k), b_k = -A_k w_k^2, and cos(x) cos(y) = (cos(x-y) + cos(x+y))/2,
// each term integrated as  dt * cos(W t_mid + P) * sinc(W dt / 2)  (no cancellation when
// W dt is small, and W = 0 for equal frequencies needs no special case).
inline double harmonics_accel_square_integral(const std::vector<Harmonic>& terms, double t0,
                                              double t1) {
    const double dt = t1 - t0;
    const double mid = 0.5 * (t0 + t1);
    auto term = [&](double w, double p) {
        const double x = 0.5 * w * dt;
        const double sinc = std::abs(x) < 1e-4 ? 1.0 - x * x / 6.0 : std::sin(x) / x;
        return dt * std::cos(w * mid + p) * sinc;
    };
    double sum = 0.0;
    for (const Harmonic& j : terms) {
        const double bj = j.amplitude * j.omega * j.omega;
        for (const Harmonic& k : terms) {
            const double bk = k.amplitude * k.omega * k.omega;
            sum += 0.5 * bj * bk *
                   (term(j.omega - k.omega, j.phase - k.phase) +
                    term(j.omega + k.omega, j.phase + k.phase));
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
