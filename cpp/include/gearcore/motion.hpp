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
