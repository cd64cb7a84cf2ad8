// The idle-rattle benchmark (gearcore.presets.rattle_benchmark in Python) built with the
// C++ core, simulated, and its rattle index printed.
//
//   rattle_index [R1|R2] [t_end t_from t_to]     (default: R2 1 0.5 1, in s)
//
// Prints "rattle_index <value>" with %.10g: RMS(loose-gear acceleration) /
// RMS(flywheel acceleration) over [t_from, t_to], both exact (the solver's integral of
// acceleration^2), the same number as gearcore.metrics.rattle(...).rattle_index.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "gearcore/model.hpp"
#include "gearcore/simulate.hpp"

namespace {

// The unit constants of gearcore.units, written the same way so the model's numbers
// are the same doubles as the Python preset's.
const double pi = 3.14159265358979323846;
const double deg = pi / 180.0;         // rad
const double rpm = 2.0 * pi / 60.0;    // rad/s
const double nm_per_deg = 180.0 / pi;  // N m/rad per N m/deg

gearcore::Model rattle_benchmark(const std::string& which) {
    const double clutch = which == "R1" ? 0.2 : 15.44;  // N m/deg
    const double omega = 800 * rpm;
    const double accel = 300.0;                     // rad/s^2, order-2 flywheel acceleration
    const double r_input = 0.030, r_loose = 0.045;  // m, base radii
    gearcore::Model m;
    m.add_inertia("flywheel", 0.0707);
    m.add_inertia("input", 0.0047);
    m.add_inertia("loose", 5e-4);
    // Prescribed flywheel: 800 rpm plus a position harmonic a/(2 omega)^2 at 2 omega.
    m.prescribe("flywheel", 0.0, omega, {{2 * omega, accel / ((2 * omega) * (2 * omega)), pi / 2}});
    m.set_speed("input", omega);
    m.set_speed("loose", omega * r_input / r_loose);
    m.add_spring("clutch", "flywheel", "input", clutch * nm_per_deg, 0.05);
    m.add_clearance("mesh", "input", "loose", 2e8, r_loose * 0.18 * deg, 200.0, r_input, r_loose,
                    gearcore::ContactLaw::elastobacklash);
    m.add_drag("drag", "loose", "", 1e-4, 0.05, 0.5);
    return m;
}

// Exact acceleration RMS of DOF `dof` over the samples nearest to [t_from, t_to].
double exact_rms(const gearcore::Solution& sol, int dof, double t_from, double t_to) {
    const double* t = sol.t.data();
    const long n = sol.filled;
    const double dt = t[1] - t[0];
    auto nearest = [&](double x) {
        return std::min(static_cast<long>(std::lower_bound(t, t + n, x - 0.5 * dt) - t), n - 1);
    };
    const long i0 = nearest(t_from), i1 = nearest(t_to);
    const double* cum = sol.acceleration_square_integral.data() + dof * sol.capacity;
    return std::sqrt(std::max(cum[i1] - cum[i0], 0.0) / (t[i1] - t[i0]));
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const std::string which = argc > 1 ? argv[1] : "R2";
        if (which != "R1" && which != "R2") {
            std::fprintf(stderr, "case must be R1 or R2, got %s\n", which.c_str());
            return 2;
        }
        const double t_end = argc > 2 ? std::atof(argv[2]) : 1.0;
        const double t_from = argc > 3 ? std::atof(argv[3]) : 0.5;
        const double t_to = argc > 4 ? std::atof(argv[4]) : t_end;
        if (!(0.0 <= t_from && t_from < t_to && t_to <= t_end)) {
            std::fprintf(stderr, "need 0 <= t_from < t_to <= t_end\n");
            return 2;
        }

        const gearcore::Model model = rattle_benchmark(which);
        gearcore::SimulationOptions opt;  // the defaults of gearcore.simulate
        opt.t_end = t_end;
        opt.dt = 1e-4;
        const gearcore::Solution sol = gearcore::simulate(model, opt);
        if (!sol.ok()) {
            std::fprintf(stderr, "integration failed at t=%g s (%s): %s\n", sol.t_reached,
                         sol.flag_name.c_str(), sol.message.c_str());
            return 1;
        }
        const double ri = exact_rms(sol, model.dof_index("loose"), t_from, t_to) /
                          exact_rms(sol, model.dof_index("flywheel"), t_from, t_to);
        std::printf("%s over [%g, %g] s: %ld steps, %ld events\n", which.c_str(), t_from, t_to,
                    sol.stats.steps, sol.stats.events);
        std::printf("rattle_index %.10g\n", ri);
        return 0;
    } catch (const std::exception& e) {  // invalid input: the core names the argument
        std::fprintf(stderr, "error: %s\n", e.what());
        return 2;
    }
}
