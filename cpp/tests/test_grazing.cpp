// Grazing contacts (issue #21): a contact approached with a small overlap enters and
// leaves within one solver step, where CVODE's sign check at the step ends cannot see
// it. Against the closed form of the piecewise-linear oscillator, every contact must be
// found down to overlaps of 1e-6 of the amplitude, with the default step cap.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "gearcore/simulate.hpp"

using namespace gearcore;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A mass on a spring to ground (w0 = 2 pi 10 rad/s), swinging from rest at x_e - A up
// to x_e + A, which lies eps*A beyond the positive flank of a clearance (contact
// stiffness 100 k, undamped, far flank out of reach). Free: x_e - A cos(w0 t); each
// contact is half an oscillation about x_c at w_c; the mass leaves with the speed it
// came with, so the motion is periodic.
struct Graze {
    double m = 1.0, w0 = 2.0 * kPi * 10.0, amplitude = 1e-3, eps;
    double k, kc, half, x_e, t_in, v_in, x_c, w_c, d, contact, flight;

    explicit Graze(double overlap) : eps(overlap) {
        k = m * w0 * w0;
        kc = 100.0 * k;
        half = 10.0 * amplitude;
        x_e = half - amplitude * (1.0 - eps);
        const double arc = std::acos(1.0 - eps);  // w0 * (half the time above the flank)
        t_in = (kPi - arc) / w0;
        v_in = amplitude * w0 * std::sqrt(eps * (2.0 - eps));
        x_c = (k * x_e + kc * half) / (k + kc);
        w_c = std::sqrt((k + kc) / m);
        d = half - x_c;
        contact = 2.0 * std::atan(v_in / (w_c * d)) / w_c;
        flight = (2.0 * kPi - 2.0 * arc) / w0;
    }
    double position(double t) const {
        if (t < t_in) return x_e - amplitude * std::cos(w0 * t);
        const double s = std::fmod(t - t_in, contact + flight);
        if (s < contact) return x_c + d * std::cos(w_c * s) + v_in / w_c * std::sin(w_c * s);
        const double r = s - contact;
        return x_e + (half - x_e) * std::cos(w0 * r) - v_in / w0 * std::sin(w0 * r);
    }
    Model model() const {
        Model mo;
        mo.add_mass("x", m);
        mo.add_spring("spring", "x", "", k, 0.0);
        mo.add_clearance("gap", "x", "", kc, 2.0 * half, 0.0, 1.0, 1.0,
                         gearcore::ContactLaw::elastobacklash);
        mo.add_load("push", "x", k * x_e, {});
        mo.set_initial("x", x_e - amplitude, 0.0);
        return mo;
    }
};

}  // namespace

TEST_CASE("grazing contacts are found down to an overlap of 1e-6 of the amplitude") {
    // A graze is resolvable where its overlap exceeds the solver's error in the
    // deflection: at the default rtol 1e-8 that is ~1e-8 m here (the run's worst position
    // error), so 1e-6 * A = 1e-9 m needs rtol 1e-10. Before the graze check, at rtol
    // 1e-8: 15, 2, 0 of 20 contacts found at eps 1e-4, 1e-5, 1e-6; at 1e-10: 8 and 4
    // at eps 1e-5 and 1e-6.
    struct Case {
        double eps, rtol, time_tol, position_tol;
    };
    // Entry times: the phase drift of the oscillation over 20 cycles (measured 2.7e-5 s
    // at rtol 1e-8, 1e-5 relative), and for a slow approach the position error over v_in.
    const std::vector<Case> cases{{1e-2, 1e-8, 5e-5, 2e-6},  {1e-3, 1e-8, 5e-5, 2e-6},
                                  {1e-4, 1e-8, 5e-5, 2e-6},  {1e-5, 1e-8, 1e-4, 2e-6},
                                  {1e-2, 1e-10, 1e-6, 1e-7}, {1e-4, 1e-10, 1e-6, 1e-7},
                                  {1e-6, 1e-10, 1e-5, 1e-7}};
    for (const Case& c : cases) {
        CAPTURE(c.eps);
        CAPTURE(c.rtol);
        const Graze g(c.eps);
        SimulationOptions opt;
        opt.t_end = 2.0;
        opt.dt = 1e-3;
        opt.rtol = c.rtol;
        const Solution sol = simulate(g.model(), opt);
        REQUIRE(sol.ok());
        // Contacts begun before t_end: entries at t_in + n (contact + flight).
        const double cycle = g.contact + g.flight;
        const long entries = static_cast<long>(std::floor((opt.t_end - g.t_in) / cycle)) + 1;
        long found = 0;
        double late = 0.0;
        for (const Event& e : sol.events) {
            if (e.to_mode != 1) continue;
            late = std::max(late, std::abs(e.t - (g.t_in + static_cast<double>(found) * cycle)));
            ++found;
        }
        CHECK(found == entries);
        CHECK(late < c.time_tol);
        double worst = 0.0;
        for (long i = 0; i < sol.filled; ++i)
            worst = std::max(worst, std::abs(sol.position[i] - g.position(sol.t[i])));
        CHECK(worst < c.position_tol);
    }
}
