// Runs that start exactly on a switching surface (issue #21): CVODE deactivates a root
// that is zero at the start and never reports the state leaving it, so the engine must
// pick the side the motion departs to. Each case failed before start_modes (the contact
// stayed open for the whole run, or until a violent slam).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "gearcore/elements/clearance.hpp"
#include "gearcore/elements/clutch_damper.hpp"
#include "gearcore/elements/gear_mesh.hpp"
#include "gearcore/simulate.hpp"
#include "network.hpp"

using namespace gearcore;

namespace {

constexpr double kPi = 3.14159265358979323846;

double last(const Solution& sol, const std::vector<double>& field, int row = 0) {
    return field[static_cast<size_t>(row) * sol.capacity + sol.filled - 1];
}

PairProfile rectangular(double k_pair, double eps, int z_pinion) {
    const double p = 2.0 * kPi / z_pinion;
    return PairProfile{{0.0, eps * p}, {{k_pair, 0.0, 0.0, 0.0}}, {{0.0, 0.0, 0.0, 0.0}}};
}

GearMeshSpec spur(double backlash) {
    GearMeshSpec s;
    s.base_radius_pinion = 0.03;
    s.base_radius_gear = 0.06;
    s.teeth_pinion = 20;
    s.teeth_gear = 40;
    s.profile = rectangular(2e8, 1.6, 20);
    s.backlash = backlash;
    s.damping = 200.0;
    s.face_width = 0.02;
    return s;
}

}  // namespace

TEST_CASE("backlash-0 clearance pushed closed at rest: the contact holds from t0") {
    // Undamped, the clearance at backlash 0 is a linear spring for a motion that stays
    // on one flank: x = F/k (1 - cos(w t)), w = sqrt(k/m). Before the fix the mass flew
    // off (50 m after 1 s) with no event.
    for (double sign : {1.0, -1.0}) {
        Model m;
        m.add_mass("x", 1.0);
        m.add_clearance("gap", "x", "", 1e4, 0.0, 0.0, 1.0, 1.0,
                        gearcore::ContactLaw::elastobacklash);
        m.add_load("push", "x", 100.0 * sign, {});
        SimulationOptions opt;
        opt.t_end = 0.2;
        opt.dt = 1e-3;
        opt.rtol = 1e-10;
        const Solution sol = simulate(m, opt);
        REQUIRE(sol.ok());
        double worst = 0.0;
        for (long i = 0; i < sol.filled; ++i) {
            const double exact = sign * 0.01 * (1.0 - std::cos(100.0 * sol.t[i]));
            worst = std::max(worst, std::abs(sol.position[i] - exact));
        }
        CHECK(worst < 1e-7);  // of a 0.02 m swing: rtol 1e-10 and the grazes at x = 0
        CHECK(sol.mode[1] == (sign > 0 ? 1 : -1));
    }
}

TEST_CASE("damped backlash-0 contact pushed closed settles at F/k") {
    Model m;
    m.add_mass("x", 1.0);
    m.add_clearance("gap", "x", "", 1e4, 0.0, 100.0, 1.0, 1.0, gearcore::ContactLaw::kelvin_voigt);
    m.add_load("push", "x", 100.0, {});
    SimulationOptions opt;
    opt.t_end = 1.0;
    opt.dt = 1e-3;
    const Solution sol = simulate(m, opt);
    REQUIRE(sol.ok());
    CHECK(last(sol, sol.position) == doctest::Approx(0.01).epsilon(1e-6));
}

TEST_CASE("a contact entered at t0 with a velocity into it: decided by the rate") {
    // x0 = 0 on the surface, v0 = +1 m/s into the flank, no force: half a period of
    // contact (pi/w), then free flight at -1 m/s. Missed, the mass keeps +1 m/s.
    Model m;
    m.add_mass("x", 1.0);
    // A 2 m backlash: the far flank stays out of reach.
    m.add_clearance("gap", "x", "", 1e4, 2.0, 0.0, 1.0, 1.0, gearcore::ContactLaw::elastobacklash);
    m.set_initial("x", 1.0, 1.0);  // exactly on the positive flank (b/2)
    SimulationOptions opt;
    opt.t_end = 0.1;
    opt.dt = 1e-3;
    opt.rtol = 1e-10;
    const Solution sol = simulate(m, opt);
    REQUIRE(sol.ok());
    CHECK(last(sol, sol.velocity) == doctest::Approx(-1.0).epsilon(1e-7));
    // Leaves at t = pi/100 from x = b/2: x(t_end) = b/2 - (t_end - pi/100).
    CHECK(last(sol, sol.position) == doctest::Approx(1.0 - (0.1 - kPi / 100.0)).epsilon(1e-7));
    REQUIRE(sol.events.size() == 1);
    // Contact ends at b/2 - band (the separation band, 2e-8 m): 2e-8 s later at 1 m/s.
    CHECK(sol.events[0].t == doctest::Approx(kPi / 100.0).epsilon(1e-6));
}

TEST_CASE("at rest on a surface, unforced at t0: the side is taken when it leaves zero") {
    // A load F sin(w t) is zero at t0 with zero rate of force: the gap's value, rate and
    // curvature are all zero, so the start leaves the surface undecided and the first
    // step that leaves zero decides it. Backlash 0 undamped is then a linear spring:
    // compare with the same model on a spring.
    auto run = [](bool clearance) {
        Model m;
        m.add_mass("x", 1.0);
        if (clearance)
            m.add_clearance("gap", "x", "", 1e4, 0.0, 0.0, 1.0, 1.0,
                            gearcore::ContactLaw::elastobacklash);
        else
            m.add_spring("gap", "x", "", 1e4, 0.0);
        m.add_load("push", "x", 0.0, {{10.0, 100.0, -0.5 * kPi}});  // 100 sin(10 t)
        SimulationOptions opt;
        opt.t_end = 1.0;
        opt.dt = 1e-3;
        opt.rtol = 1e-10;
        return simulate(m, opt);
    };
    const Solution gap = run(true), spring = run(false);
    REQUIRE(gap.ok());
    REQUIRE(spring.ok());
    double worst = 0.0;
    for (long i = 0; i < gap.filled; ++i)
        worst = std::max(worst, std::abs(gap.position[i] - spring.position[i]));
    CHECK(worst < 1e-8);  // of ~0.01 m: both at rtol 1e-10
}

TEST_CASE("gear pair at rest with a pinion torque, backlash 0: no slam") {
    // Before the fix the gear stood still for 5 ms while the pinion spun up, then the
    // pair met at 2.7 MN. A suddenly applied torque on a mesh at rest gives at most
    // twice the static mesh force T/r_b1 (undamped step response), less with damping.
    Model m;
    m.add_inertia("pinion", 1e-3);
    m.add_inertia("gear", 4e-3);
    m.add_gear_mesh("mesh", "pinion", "gear", spur(0.0));
    m.add_load("torque", "pinion", 10.0, {});
    SimulationOptions opt;
    opt.t_end = 5e-3;
    opt.dt = 1e-5;
    const Solution sol = simulate(m, opt);
    REQUIRE(sol.ok());
    const double static_force = 10.0 / 0.03;
    double peak = 0.0;
    for (long i = 0; i < sol.filled; ++i) peak = std::max(peak, sol.force[i]);
    CHECK(peak < 2.05 * static_force);
    CHECK(sol.force[static_cast<size_t>(sol.filled) / 2] > 0.0);
    CHECK(sol.mode[1] == 1);
    CHECK(last(sol, sol.position, 1) > 0.0);  // driven: theta_g counts in its own sense
}

TEST_CASE("gear pair on its nominal motion under load, on the flank: as 1 pm inside it") {
    // 1500 rpm, 20 N m on the pinion and the reaction on the gear, started on the
    // nominal (rigid) motion with delta exactly on the drive flank (backlash 0: delta = 0;
    // else the gear set back by b/2). The reference starts 1 pm inside the gap, where
    // the flank is an ordinary root. Before the fix the flank stayed open: 248 kN at
    // the first meeting. The peak here (~4x the static force) is the suddenly applied
    // load on the alternating one/two-pair stiffness, the same in the reference.
    for (double backlash : {0.0, 1e-4}) {
        auto run = [&](double inside) {
            Model m;
            const double w = 1500.0 * 2.0 * kPi / 60.0;
            m.add_inertia("pinion", 1e-3);
            m.add_inertia("gear", 4e-3);
            m.set_speed("pinion", w);
            m.set_speed("gear", w * 0.03 / 0.06);  // kinematically consistent: delta_nom = 0
            m.add_gear_mesh("mesh", "pinion", "gear", spur(backlash));
            m.add_load("drive", "pinion", 20.0, {});
            m.add_load("brake", "gear", -40.0, {});  // the reaction: 20 N m * r_b2/r_b1
            // delta(0) = r_b1 theta_p - r_b2 theta_g = b/2 - inside.
            const double gear0 = -(0.5 * backlash - inside) / 0.06;
            if (gear0 != 0.0) m.set_initial("gear", gear0, std::nullopt);
            SimulationOptions opt;
            opt.t_end = 5e-3;
            opt.dt = 1e-5;
            opt.rtol = 1e-9;
            return simulate(m, opt);
        };
        const Solution on = run(0.0), near = run(1e-12);
        REQUIRE(on.ok());
        REQUIRE(near.ok());
        CHECK(on.mode[1] == 1);
        double peak = 0.0, worst = 0.0;
        for (long i = 0; i < on.filled; ++i) {
            peak = std::max(peak, on.force[i]);
            worst = std::max(worst, std::abs(on.force[i] - near.force[i]));
        }
        CHECK(peak < 5.0 * 20.0 / 0.03);
        // 1 pm of 2-3 um static deflection: ~1e-6 relative, plus rtol 1e-9 over 5 ms.
        CHECK(worst < 1e-4 * peak);
    }
}

TEST_CASE("clutch damper started at a stage boundary: the side the torque pushes to") {
    // Idle stage to 0.1 rad at 10 N m/rad, then 100 N m/rad (coast mirrors drive). The
    // twist starts exactly at 0.1 rad at rest. Under +3 N m it goes outwards, to the
    // equilibrium in stage 1 at 0.1 + (3 - 1)/100 = 0.12 rad; left in the idle mode
    // (before the fix) its line continued to 0.3 rad with no root to correct it. Under
    // -3 N m it goes inwards, through the idle stage to -0.12 rad.
    std::vector<ClutchStage> drive{{0.1, 10.0, 0.0, 0.5}, {1.0, 100.0, 0.0, 0.5}};
    for (double torque : {3.0, -3.0}) {
        Model m;
        m.add_inertia("hub", 1e-2);
        m.add_clutch_damper("clutch", "hub", "", drive, {}, 1e4, 1e-3);
        m.set_initial("hub", 0.1, 0.0);
        m.add_load("torque", "hub", torque, {});
        SimulationOptions opt;
        opt.t_end = 2.0;
        opt.dt = 1e-3;
        const Solution sol = simulate(m, opt);
        REQUIRE(sol.ok());
        CHECK(sol.mode[1] == (torque > 0 ? 1 : 0));
        CHECK(last(sol, sol.position) == doctest::Approx(torque > 0 ? 0.12 : -0.12).epsilon(1e-4));
    }
}

TEST_CASE("surface_rates match finite differences along a motion, every element kind") {
    // delta(t) = d0 + v t + a t^2/2 and phi(t) = f0 + w t + al t^2/2: central differences
    // of surfaces() at +-h against the element's first and second derivatives.
    auto check = [](const Element& e, double d0, double v, double a, double f0, double w, double al,
                    int mode) {
        const int n = e.num_surfaces();
        std::vector<double> gp(n), gm(n), g0(n), dg(n), d2g(n);
        auto input = [&](double t) {
            LawInput in;
            in.t = t;
            in.delta = d0 + v * t + 0.5 * a * t * t;
            in.rate = v + a * t;
            in.phase = f0 + w * t + 0.5 * al * t * t;
            in.phase_rate = w + al * t;
            in.mode = mode;
            return in;
        };
        // Central differences with one Richardson step (error O(h^4)): a phase surface
        // near its extremum has a third derivative that plain differences would show.
        auto differences = [&](double h, std::vector<double>& d1, std::vector<double>& d2) {
            e.surfaces(input(h), gp.data());
            e.surfaces(input(-h), gm.data());
            e.surfaces(input(0.0), g0.data());
            for (int i = 0; i < n; ++i) {
                d1[i] = (gp[i] - gm[i]) / (2.0 * h);
                d2[i] = (gp[i] - 2.0 * g0[i] + gm[i]) / (h * h);
            }
        };
        std::vector<double> a1(n), a2(n), b1(n), b2(n);
        differences(2e-5, a1, a2);
        differences(1e-5, b1, b2);
        e.surface_rates(input(0.0), a, al, dg.data(), d2g.data());
        for (int i = 0; i < n; ++i) {
            const double fd1 = (4.0 * b1[i] - a1[i]) / 3.0;
            const double fd2 = (4.0 * b2[i] - a2[i]) / 3.0;
            // Relative, with an absolute floor below the smallest physical term (a flank's
            // rate ~0.02 m/s, its curvature ~15 m/s^2) and above what remains of the
            // differences' error (~1e-9 on a phase surface of rate ~400).
            CHECK(std::abs(dg[i] - fd1) <= 1e-6 * std::abs(fd1) + 1e-8);
            CHECK(std::abs(d2g[i] - fd2) <= 1e-4 * std::abs(fd2) + 1e-5);
        }
    };
    Clearance gap("gap", {{0, 1.0}}, 1e5, 1e-4, 10.0, ContactLaw::elastobacklash);
    check(gap, 2e-5, 0.3, 40.0, 0.0, 0.0, 0.0, 0);
    ClutchDamper clutch("clutch", {{0, 1.0}}, {{0.1, 10.0, 0.5, 0.1}, {0.3, 50.0, 1.0, 0.1}},
                        {{0.05, 20.0, 0.5, 0.1}}, 1e4, 1e-2);
    check(clutch, 0.08, -0.7, 30.0, 0.0, 0.0, 0.0, 0);
    // A gear mesh with phase events, per-tooth errors and a mesh offset whose error and
    // backlash vary with the phase: every term of the derivative is exercised.
    GearMeshSpec s = spur(1e-4);
    s.pinion_errors.assign(20, 0.0);
    for (int i = 0; i < 20; ++i) s.pinion_errors[i] = 2e-6 * std::sin(0.7 * i);
    const double p = 2.0 * kPi / 20.0;
    s.offset.knots = {0.0, 40.0 * p};
    s.offset.error = {{1e-6, 2e-6, -3e-7, 1e-8}};
    s.offset.backlash = {{2e-6, 1e-6, 2e-7, -1e-9}};
    GearMesh mesh("mesh", 0, 1, s);
    std::vector<int> none(mesh.num_surfaces(), 0);
    LawInput start;
    // At 3.1 p the slots hold pairs 1, 2, 3 at local phases 2.1 p (inside the C1 blend
    // of the error beyond the zone), 1.1 p and 0.1 p: away from the blend's ends, where
    // the error's curvature jumps, and from the phase events at 0 and 0.6 p (mod p).
    start.phase = 3.1 * p;
    const int mode = mesh.mode_for(start, none.data());
    check(mesh, 3e-5, 0.02, 15.0, 3.1 * p, 40.0, 900.0, mode);
}
