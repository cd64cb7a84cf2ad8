// Exact stick–slip friction (gearcore/stick_slip.hpp, src/stick_slip.cpp) against closed
// forms: the friction loop of a prescribed twist, a stuck clutch as a rigid coupling,
// break-away at the friction torque, no drift while stuck, the projected Jacobian, and
// the errors.
#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "gearcore/elements/clutch_damper.hpp"
#include "gearcore/elements/drag.hpp"
#include "gearcore/simulate.hpp"
#include "gearcore/stick_slip.hpp"
#include "jacobian_check.hpp"
#include "network.hpp"

using namespace gearcore;

namespace {

constexpr double kPi = 3.14159265358979323846;

double at(const Solution& sol, const std::vector<double>& field, int row, long k) {
    return field[static_cast<size_t>(row) * sol.capacity + k];
}

int mode_at(const Solution& sol, int element, long k) {
    return sol.mode[static_cast<size_t>(element) * sol.capacity + k];
}

// One idle stage of 0.2 rad at 10 N m/rad with friction T_f, no viscous damping.
std::vector<ClutchStage> idle(double friction) { return {{0.2, 10.0, friction, 0.0}}; }

// Flywheel J1 driven by T0 cos(w t + phase), clutch (one stage, T_f) to the input J2.
Model coupled(double j1, double j2, double t0, double w, double phase, double friction) {
    Model m;
    m.add_inertia("fly", j1);
    m.add_inertia("input", j2);
    m.add_clutch_damper("clutch", "fly", "input", idle(friction), {}, 1e5, 1e-3, 1.0, 1.0,
                        FrictionLaw::stick_slip);
    m.add_load("engine", "fly", 0.0, {{w, t0, phase}});
    return m;
}

}  // namespace

TEST_CASE("mode packing: 3 * stage + slip") {
    for (int base = -45; base <= 45; ++base)
        for (int slip = -1; slip <= 1; ++slip) {
            const int mode = friction_mode(base, slip);
            CHECK(friction_base(mode) == base);
            CHECK(friction_slip(mode) == slip);
        }
}

TEST_CASE("sliding laws: +-T_f constant in the rate, no friction while stuck") {
    const ClutchDamper c("c", {{0, 1.0}}, idle(0.6), {}, 1e5, 1e-3, FrictionLaw::stick_slip);
    LawInput in;
    in.delta = 0.01;
    in.rate = -3.0;  // the slip state decides, not the rate's sign
    in.mode = friction_mode(0, 1);
    CHECK(c.evaluate(in).force == doctest::Approx(0.1 + 0.6));
    CHECK(c.evaluate(in).d_rate == 0.0);
    in.mode = friction_mode(0, -1);
    CHECK(c.evaluate(in).force == doctest::Approx(0.1 - 0.6));
    in.mode = friction_mode(0, 0);
    CHECK(c.evaluate(in).force == doctest::Approx(0.1));
    CHECK(c.friction_limit(in) == 0.6);
    const Drag d("d", {{0, 1.0}}, 0.5, 2.0, 0.1, FrictionLaw::stick_slip);
    in.mode = -1;
    CHECK(d.evaluate(in).force == doctest::Approx(0.5 * -3.0 - 2.0));
    CHECK(d.evaluate(in).d_rate == 0.5);
    CHECK(d.friction_limit(in) == 2.0);
    // The default stays tanh, with no exact friction.
    const Drag smooth("d", {{0, 1.0}}, 0.5, 2.0, 0.1);
    CHECK(smooth.friction_limit(in) < 0.0);
    CHECK(smooth.evaluate(in).force == 0.5 * -3.0 + 2.0 * std::tanh(-3.0 / 0.1));
}

TEST_CASE("friction loop of a prescribed sinusoidal twist: area 4 T_f A") {
    // delta = A sin(w t) imposed (the clutch between a prescribed DOF and ground), inside
    // the idle stage. The spring's part of the loop integral telescopes to zero under
    // the trapezoid rule, and the friction jumps by 2 T_f at the reversals, where delta
    // moves by at most A w^2 dt^2 / 2 ~ 1e-8 rad in a sample: 1e-6 relative is ample.
    const double amplitude = 0.05, w = 2.0 * kPi * 10.0, friction = 0.6;
    Model m;
    m.add_inertia("fly", 0.07);
    m.prescribe("fly", 0.0, 0.0, {{w, amplitude, -0.5 * kPi}});
    m.add_inertia("spare", 1.0);  // a free DOF for the solver
    m.add_spring("hold", "spare", "", 100.0, 1.0);
    m.add_clutch_damper("clutch", "fly", "", idle(friction), {}, 1e5, 1e-3, 1.0, 1.0,
                        FrictionLaw::stick_slip);
    SimulationOptions opt;
    opt.t_end = 0.2;
    opt.dt = 1e-5;
    const Solution sol = simulate(m, opt);
    REQUIRE(sol.ok());
    double area = 0.0;
    for (long k = 10000; k < 20000; ++k)  // the second period, 0.1 .. 0.2 s
        area += 0.5 * (at(sol, sol.force, 1, k) + at(sol, sol.force, 1, k + 1)) *
                (at(sol, sol.position, 0, k + 1) - at(sol, sol.position, 0, k));
    CHECK(area == doctest::Approx(4.0 * friction * amplitude).epsilon(1e-6));
    // Two reversals a period, each an event from one sliding side to the other.
    CHECK(sol.events.size() == 4);
    for (const Event& e : sol.events) CHECK(e.from_mode == -e.to_mode);
    CHECK(mode_at(sol, 1, 100) == 1);    // t = 1 ms, delta' > 0
    CHECK(mode_at(sol, 1, 3000) == -1);  // t = 30 ms, delta' < 0
}

TEST_CASE("a stuck clutch transmits like a rigid coupling") {
    // J2/(J1+J2) T0 = 0.33 N m < T_f = 2 N m: stuck throughout. From rest the pair moves
    // as one inertia J = J1 + J2: theta = T0 (1 - cos w t) / (J w^2), and the clutch
    // transmits J2 theta'' = J2 T0 cos(w t) / J.
    const double j1 = 0.07, j2 = 0.005, t0 = 5.0, w = 2.0 * kPi * 13.3;
    const Model m = coupled(j1, j2, t0, w, 0.0, 2.0);
    SimulationOptions opt;
    opt.t_end = 2.0;
    opt.dt = 1e-4;
    opt.rtol = 1e-10;
    const Solution sol = simulate(m, opt);
    REQUIRE(sol.ok());
    CHECK(sol.events.empty());
    const double j = j1 + j2, scale = t0 / (j * w * w);
    double worst = 0.0, drift = 0.0, torque = 0.0;
    for (long k = 0; k < sol.filled; ++k) {
        const double t = sol.t[k];
        const double exact = scale * (1.0 - std::cos(w * t));
        worst = std::max(worst, std::abs(at(sol, sol.position, 1, k) - exact));
        drift =
            std::max(drift, std::abs(at(sol, sol.position, 0, k) - at(sol, sol.position, 1, k)));
        torque =
            std::max(torque, std::abs(at(sol, sol.force, 0, k) - j2 * t0 * std::cos(w * t) / j));
        CHECK(mode_at(sol, 0, k) == 0);
    }
    // rtol 1e-10 over 27 periods: the global error of the velocity grows linearly (2.7e-8
    // rad/s at 2 s of a 0.8 rad/s amplitude), of the angle to 2.5e-8 rad of 9.5e-3 (the
    // tanh law at v_reg = 1e-3 rad/s creeps by 1.8e-6 rad in the same run).
    CHECK(worst < 5e-6 * scale);
    CHECK(drift < 1e-12 * scale);        // the twist: no drift while stuck
    CHECK(torque < 1e-9 * j2 * t0 / j);  // the constraint force, from the same solve
}

TEST_CASE("break-away when the transmitted torque reaches T_f") {
    // T0 sin(w t) on the flywheel, stuck at first: the clutch transmits
    // J2/(J1+J2) T0 sin(w t), which reaches T_f at t* = asin(T_f J / (J2 T0)) / w; then it
    // slides forwards (delta' > 0, mode +1) with T_f + k delta.
    const double j1 = 0.07, j2 = 0.005, t0 = 40.0, w = 2.0 * kPi * 5.0, friction = 2.0;
    const Model m = coupled(j1, j2, t0, w, -0.5 * kPi, friction);
    SimulationOptions opt;
    opt.t_end = 0.04;
    opt.dt = 1e-5;
    opt.rtol = 1e-10;
    const Solution sol = simulate(m, opt);
    REQUIRE(sol.ok());
    REQUIRE(!sol.events.empty());
    const double t_star = std::asin(friction * (j1 + j2) / (j2 * t0)) / w;
    CHECK(sol.events[0].t == doctest::Approx(t_star).epsilon(1e-8));
    CHECK(sol.events[0].from_mode == 0);
    CHECK(sol.events[0].to_mode == 1);
    const long k = static_cast<long>(std::ceil(t_star / opt.dt)) + 10;
    const double twist = at(sol, sol.position, 0, k) - at(sol, sol.position, 1, k);
    CHECK(twist > 0.0);
    CHECK(at(sol, sol.force, 0, k) == doctest::Approx(10.0 * twist + friction).epsilon(1e-12));
}

TEST_CASE("Jacobian projected on the stuck constraints, against differences") {
    // fly - clutch - input - drag(ground); input - spring - loose - drag(ground), the
    // loose gear at a rate of its own: the clutch and the input's drag stuck, the loose
    // gear's drag sliding. The laws are linear in each mode, so the steps can be large:
    // the stuck DOFs' accelerations are differences of forces ~ 1e3 rad/s^2 cancelling
    // to rounding, which a 1e-9 step would amplify to ~1e-4.
    Model m;
    m.add_inertia("fly", 0.07);
    m.add_inertia("input", 0.005);
    m.add_inertia("loose", 0.001);
    m.add_clutch_damper("clutch", "fly", "input", {{0.2, 10.0, 50.0, 0.3}}, {}, 1e5, 1e-3, 1.0, 1.0,
                        FrictionLaw::stick_slip);
    m.add_drag("input_drag", "input", "", 0.01, 40.0, 0.1, 1.0, 1.0, FrictionLaw::stick_slip);
    m.add_spring("mesh", "input", "loose", 2000.0, 0.5);
    m.add_drag("loose_drag", "loose", "", 0.02, 0.3, 0.1, 1.0, 1.0, FrictionLaw::stick_slip);
    m.add_load("engine", "fly", 1.0, {});
    Network net(m);
    // Positions fly, input, loose; velocities: the clutch and input at rest, loose moving.
    const std::vector<double> y = {0.01, 0.002, -0.001, 0.0, 0.0, 0.7};
    check_jacobian(net, y, 0.0, 1e-6, 1e-5);
    CHECK(friction_slip(net.modes()[0]) == 0);
    CHECK(friction_slip(net.modes()[1]) == 0);
    CHECK(friction_slip(net.modes()[3]) == 1);
    std::vector<double> ydot(6);
    net.derivatives(0.0, y.data(), ydot.data());
    CHECK(ydot[3] == doctest::Approx(0.0).scale(1.0));  // fly held by the stuck chain
    CHECK(ydot[4] == doctest::Approx(0.0).scale(1.0));
}

TEST_CASE("exact-friction errors name the element and value") {
    // Two exact frictions on the same DOF stuck together: the split is undetermined.
    Model m;
    m.add_inertia("gear", 0.01);
    m.add_drag("bearing", "gear", "", 0.0, 1.0, 0.1, 1.0, 1.0, FrictionLaw::stick_slip);
    m.add_drag("churning", "gear", "", 0.0, 0.5, 0.1, 1.0, 1.0, FrictionLaw::stick_slip);
    m.add_load("push", "gear", 0.1, {});
    SimulationOptions opt;
    opt.t_end = 0.01;
    std::string message;
    try {
        simulate(m, opt);
    } catch (const std::invalid_argument& e) {
        message = e.what();
    }
    CHECK(message.find("'bearing', 'churning'") != std::string::npos);
    CHECK(message.find("statically undetermined") != std::string::npos);
    // Too many stages to pack with the slip state.
    std::vector<ClutchStage> many;
    for (int i = 1; i <= 40; ++i) many.push_back({0.01 * i, 10.0, 0.1, 0.0});
    message.clear();
    try {
        ClutchDamper("c", {{0, 1.0}}, many, {}, 1e5, 1e-3, FrictionLaw::stick_slip);
    } catch (const std::invalid_argument& e) {
        message = e.what();
    }
    CHECK(message.find("at most 39 stages per side") != std::string::npos);
    CHECK(message.find("got 40") != std::string::npos);
    CHECK_NOTHROW(ClutchDamper("c", {{0, 1.0}}, many, {}, 1e5, 1e-3));  // tanh: up to 100
}
