// The multi-stage clutch damper: curve values and continuity, friction, derivatives in
// every mode, switching surfaces and the mode logic, validation, located stage events.
#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "gearcore/elements/clutch_damper.hpp"
#include "gearcore/simulate.hpp"
#include "network.hpp"

using namespace gearcore;

namespace {

// Drive: idle 0.1 rad at 10 N m/rad, main to 0.3 rad at 100; coast: idle 0.05 rad at 10,
// main to 0.2 rad at 50; end stops 1e4. Torques at the drive ends: 1, 21; coast: 0.5, 8.
// The idle stage has the same law both ways (travel differs): zero twist is no boundary.
ClutchDamper two_stage(double friction_speed = 0.01) {
    return ClutchDamper("c", {{0, 1.0}}, {{0.1, 10.0, 0.3, 0.0}, {0.3, 100.0, 0.8, 0.02}},
                        {{0.05, 10.0, 0.3, 0.0}, {0.2, 50.0, 0.5, 0.01}}, 1e4, friction_speed);
}

LawInput at(double delta, double rate, int mode) {
    LawInput in;
    in.delta = delta;
    in.rate = rate;
    in.mode = mode;
    return in;
}

// The message of the std::invalid_argument thrown by f ("" if none).
std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "";
}

// Central differences. The law is linear in delta, so hd only meets rounding; in rate the
// tanh knee (width v_reg >= 0.01 here) bounds the O(h^2) truncation at hr = 1e-5 to ~1e-8
// relative, and rounding of forces up to ~1e3 N m (continued end stops) to ~1e-8.
void check_derivatives(const Element& e, const LawInput& in) {
    const LawOutput out = e.evaluate(in);
    const double hd = 1e-7 * std::max(1.0, std::abs(in.delta));
    const double hr = 1e-5 * std::max(1.0, std::abs(in.rate));
    LawInput p = in, m = in;
    p.delta += hd;
    m.delta -= hd;
    const double fd_delta = (e.evaluate(p).force - e.evaluate(m).force) / (2 * hd);
    p = in;
    m = in;
    p.rate += hr;
    m.rate -= hr;
    const double fd_rate = (e.evaluate(p).force - e.evaluate(m).force) / (2 * hr);
    CHECK(out.d_delta == doctest::Approx(fd_delta).epsilon(1e-6));
    CHECK(out.d_rate == doctest::Approx(fd_rate).epsilon(1e-6));
}

}  // namespace

TEST_CASE("clutch damper: the piecewise-linear curve on both sides") {
    const ClutchDamper c = two_stage();
    CHECK(c.kind() == std::string("clutch_damper"));
    CHECK_FALSE(c.idle_split());
    // (delta, torque) by hand from the stage table.
    const std::vector<std::pair<double, double>> table = {
        {0.0, 0.0},    {0.05, 0.5},   {0.1, 1.0},   {0.2, 11.0},  {0.3, 21.0},    {0.31, 121.0},
        {-0.02, -0.2}, {-0.05, -0.5}, {-0.1, -3.0}, {-0.2, -8.0}, {-0.25, -508.0}};
    for (const auto& [delta, torque] : table) {
        CAPTURE(delta);
        CHECK(c.spring_torque(delta) == doctest::Approx(torque).epsilon(1e-12).scale(1.0));
        // At rest (rate 0) the law in the mode of the region is the curve.
        CHECK(c.evaluate(at(delta, 0.0, c.mode_at(delta))).force ==
              doctest::Approx(torque).epsilon(1e-12).scale(1.0));
    }
    CHECK(c.rest_stiffness() == 10.0);
    CHECK(c.rest_damping() == 0.0);
    CHECK(c.deflection_scale() == doctest::Approx(0.05));
}

TEST_CASE("clutch damper: continuous at every boundary, friction changes there") {
    const ClutchDamper c = two_stage();
    const std::vector<double> b = {-0.2, -0.05, 0.1, 0.3};
    REQUIRE(c.boundaries() == b);
    REQUIRE(c.num_surfaces() == 4);
    // Friction T_f and damping c of each mode, from the table (end stops keep the last
    // stage's): modes -2..2.
    const double friction[5] = {0.5, 0.5, 0.3, 0.8, 0.8};
    const double damping[5] = {0.01, 0.01, 0.0, 0.02, 0.02};
    for (size_t s = 0; s < b.size(); ++s) {
        const int below = static_cast<int>(s) - 2, above = below + 1;
        CAPTURE(b[s]);
        const double f_below = c.evaluate(at(b[s], 0.0, below)).force;
        const double f_above = c.evaluate(at(b[s], 0.0, above)).force;
        // Anchored lines: equal to rounding of k*delta (k up to 1e4, delta 0.3).
        CHECK(f_below == doctest::Approx(f_above).epsilon(1e-13).scale(1.0));
        // Sliding far above friction_speed: the jump is the change of friction + damping.
        const double v = 5.0;
        const double jump =
            c.evaluate(at(b[s], v, above)).force - c.evaluate(at(b[s], v, below)).force;
        const double expected = (friction[above + 2] - friction[below + 2]) +
                                v * (damping[above + 2] - damping[below + 2]);
        CHECK(jump == doctest::Approx(expected).epsilon(1e-9).scale(1.0));
    }
    // The law inside a mode continues its line past the boundary (smooth RHS between
    // events): mode 0 beyond the idle travel is still 10 N m/rad.
    CHECK(c.evaluate(at(0.2, 0.0, 0)).force == doctest::Approx(2.0));
    CHECK(c.evaluate(at(-0.2, 0.0, 0)).force == doctest::Approx(-2.0));
    CHECK(c.evaluate(at(0.0, 0.0, 1)).force == doctest::Approx(1.0 - 100.0 * 0.1));
}

TEST_CASE("clutch damper: regularized friction and viscous parts") {
    const ClutchDamper c = two_stage(0.01);
    // Mode 1: spring + c*rate + T_f*tanh(rate/v).
    for (double rate : {-3.0, -0.01, 0.0, 0.004, 0.5}) {
        CAPTURE(rate);
        const double expected = 11.0 + 0.02 * rate + 0.8 * std::tanh(rate / 0.01);
        CHECK(c.evaluate(at(0.2, rate, 1)).force == doctest::Approx(expected).epsilon(1e-14));
    }
    // Sliding fast, friction is the full T_f with the sign of the rate (a hysteresis loop
    // of height 2 T_f).
    CHECK(c.evaluate(at(0.05, 1.0, 0)).force - c.evaluate(at(0.05, -1.0, 0)).force ==
          doctest::Approx(2 * 0.3).epsilon(1e-12));
}

TEST_CASE("clutch damper: derivatives against finite differences in every mode") {
    const ClutchDamper c = two_stage(0.05);
    for (int mode = c.min_mode(); mode <= c.max_mode(); ++mode)
        for (double delta : {-0.27, -0.12, -0.01, 0.0, 0.07, 0.2, 0.35})  // continuations too
            for (double rate : {-2.0, -0.03, 0.0, 0.01, 0.08, 1.5}) {
                CAPTURE(mode);
                CAPTURE(delta);
                CAPTURE(rate);
                check_derivatives(c, at(delta, rate, mode));
            }
}

TEST_CASE("clutch damper: surfaces and modes, ties decided by the crossing direction") {
    const ClutchDamper c = two_stage();
    double g[4];
    c.surfaces(at(0.15, 0.0, 0), g);
    CHECK(g[0] == doctest::Approx(0.35));
    CHECK(g[1] == doctest::Approx(0.2));
    CHECK(g[2] == doctest::Approx(0.05));
    CHECK(g[3] == doctest::Approx(-0.15));
    CHECK(c.min_mode() == -2);
    CHECK(c.max_mode() == 2);
    const int none[4] = {0, 0, 0, 0};
    // Away from boundaries the mode is the region, whatever the current mode.
    for (int current : {-2, 0, 2}) {
        CHECK(c.mode_for(at(-0.3, 0.0, current), none) == -2);
        CHECK(c.mode_for(at(-0.1, 0.0, current), none) == -1);
        CHECK(c.mode_for(at(0.0, 0.0, current), none) == 0);
        CHECK(c.mode_for(at(0.2, 0.0, current), none) == 1);
        CHECK(c.mode_for(at(0.4, 0.0, current), none) == 2);
    }
    // At a root delta sits on the boundary to rounding, on either side of it: CVODE's
    // direction decides. Leaving the idle stage at 0.1 rad and coming back:
    const double eps = 1e-16;
    const int rising2[4] = {0, 0, 1, 0}, falling2[4] = {0, 0, -1, 0};
    CHECK(c.mode_for(at(0.1 - eps, 1.0, 0), rising2) == 1);
    CHECK(c.mode_for(at(0.1 + eps, -1.0, 1), falling2) == 0);
    // Into the coast main stage at -0.05 (falling), back out (rising).
    const int falling1[4] = {0, -1, 0, 0}, rising1[4] = {0, 1, 0, 0};
    CHECK(c.mode_for(at(-0.05 + eps, -1.0, 0), falling1) == -1);
    CHECK(c.mode_for(at(-0.05 - eps, 1.0, -1), rising1) == 0);
    // Onto the drive end stop and the coast end stop.
    const int rising3[4] = {0, 0, 0, 1}, falling0[4] = {-1, 0, 0, 0};
    CHECK(c.mode_for(at(0.3, 1.0, 1), rising3) == 2);
    CHECK(c.mode_for(at(-0.2, -1.0, -1), falling0) == -2);
    // Exactly on a boundary with no crossing reported: the current mode stands if it
    // borders the boundary, otherwise the inner region.
    CHECK(c.mode_for(at(0.1, 0.0, 1), none) == 1);
    CHECK(c.mode_for(at(0.1, 0.0, 0), none) == 0);
    CHECK(c.mode_for(at(0.1, 0.0, -2), none) == 0);
    CHECK(c.mode_for(at(-0.2, 0.0, -2), none) == -2);
    CHECK(c.mode_at(0.1) == 0);
    CHECK(c.mode_at(-0.05) == 0);
    CHECK(c.mode_at(0.3) == 1);
}

TEST_CASE("clutch damper: an idle stage that differs between the sides splits at zero") {
    // Coast idle 20 N m/rad against drive's 10: a kink at zero twist, so a boundary there;
    // mode 0 is the drive half, -1 the coast half, coast stage 1 is -2, its end stop -3.
    ClutchDamper c("c", {{0, 1.0}}, {{0.1, 10.0, 0.3, 0.0}, {0.3, 100.0, 0.3, 0.0}},
                   {{0.05, 20.0, 0.3, 0.0}, {0.2, 50.0, 0.3, 0.0}}, 1e4, 0.01);
    CHECK(c.idle_split());
    CHECK(c.boundaries() == std::vector<double>{-0.2, -0.05, 0.0, 0.1, 0.3});
    CHECK(c.min_mode() == -3);
    CHECK(c.max_mode() == 2);
    CHECK(c.mode_at(0.0) == 0);
    CHECK(c.mode_at(-0.01) == -1);
    CHECK(c.mode_at(-0.1) == -2);
    CHECK(c.mode_at(-0.3) == -3);
    CHECK(c.spring_torque(-0.05) == doctest::Approx(-1.0));
    CHECK(c.spring_torque(-0.1) == doctest::Approx(-1.0 - 50.0 * 0.05));
    CHECK(c.spring_torque(-0.25) == doctest::Approx(-1.0 - 7.5 - 1e4 * 0.05));
    CHECK(c.evaluate(at(0.0, 0.0, -1)).force == 0.0);
    CHECK(c.evaluate(at(0.0, 0.0, 0)).force == 0.0);
    const int rising[5] = {0, 0, 1, 0, 0};
    CHECK(c.mode_for(at(0.0, 1.0, -1), rising) == 0);
    // The slope a small symmetric oscillation about zero sees.
    CHECK(c.rest_stiffness() == doctest::Approx(15.0));
    // A friction difference alone splits the idle stage too.
    ClutchDamper f("f", {{0, 1.0}}, {{0.1, 10.0, 0.3, 0.0}}, {{0.1, 10.0, 0.4, 0.0}}, 1e4, 0.01);
    CHECK(f.idle_split());
}

TEST_CASE("clutch damper: coast defaults to the mirror image of drive") {
    ClutchDamper c("c", {{0, 1.0}}, {{0.1, 10.0, 0.3, 0.0}, {0.3, 100.0, 0.3, 0.0}}, {}, 1e4, 0.01);
    CHECK_FALSE(c.idle_split());
    CHECK(c.coast().size() == 2);
    for (double d : {0.03, 0.1, 0.2, 0.3, 0.4})
        CHECK(c.spring_torque(-d) == doctest::Approx(-c.spring_torque(d)).epsilon(1e-14));
    CHECK(c.boundaries() == std::vector<double>{-0.3, -0.1, 0.1, 0.3});
}

TEST_CASE("clutch damper: validation names the element, the argument and the value") {
    auto make = [](std::vector<ClutchStage> drive, std::vector<ClutchStage> coast = {},
                   double stop = 1e4, double v = 0.01) {
        return [=] { ClutchDamper("cd", {{0, 1.0}}, drive, coast, stop, v); };
    };
    CHECK(error_of(make({})) ==
          "clutch_damper 'cd': drive_stages needs at least one stage, got none");
    const std::string order = error_of(make({{0.2, 10.0}, {0.1, 50.0}}));
    CHECK(order.find("clutch_damper 'cd': drive_stages[1] end_angle must be greater") == 0);
    CHECK(order.find("got 0.10000000000000001") != std::string::npos);
    CHECK(error_of(make({{0.2, 10.0}, {0.2, 50.0}})).find("drive_stages[1] end_angle") !=
          std::string::npos);
    CHECK(error_of(make({{-0.1, 10.0}})) ==
          "clutch_damper 'cd': drive_stages[0] end_angle must be a positive finite number, got "
          "-0.10000000000000001");
    CHECK(
        error_of(make({{0.1, -10.0}})) ==
        "clutch_damper 'cd': drive_stages[0] stiffness must be a positive finite number, got -10");
    CHECK(error_of(make({{0.1, 0.0}})).find("drive_stages[0] stiffness") != std::string::npos);
    CHECK(error_of(make({{0.1, 10.0, -0.5, 0.0}})) ==
          "clutch_damper 'cd': drive_stages[0] friction must be a non-negative finite number, got "
          "-0.5");
    CHECK(error_of(make({{0.1, 10.0, 0.0, -1.0}})).find("drive_stages[0] damping") !=
          std::string::npos);
    CHECK(error_of(make({{0.1, 10.0}}, {{0.1, 10.0}, {0.05, 10.0}}))
              .find("coast_stages[1] end_angle must be greater") != std::string::npos);
    CHECK(error_of(make({{0.1, 10.0}}, {{0.1, std::nan("")}})).find("coast_stages[0] stiffness") !=
          std::string::npos);
    CHECK(error_of(make({{0.1, 10.0}}, {}, 0.0)) ==
          "clutch_damper 'cd': end_stop_stiffness must be a positive finite number, got 0");
    CHECK(error_of(make({{0.1, 10.0}}, {}, 1e4, 0.0)) ==
          "clutch_damper 'cd': friction_speed must be a positive finite number, got 0");
    CHECK(error_of(make(std::vector<ClutchStage>(101, ClutchStage{0.1, 1.0})))
              .find("at most 100 stages, got 101") != std::string::npos);
    CHECK(error_of(make({{0.1, 10.0}})).empty());

    Model m;
    m.add_inertia("a", 1.0);
    CHECK(error_of([&] {
              m.add_clutch_damper("cd", "a", "zz", {{0.1, 10.0}}, {}, 1e4, 0.01);
          }).find("unknown DOF 'zz'") == 0);
    m.add_clutch_damper("cd", "a", "", {{0.1, 10.0}}, {}, 1e4, 0.01);
    CHECK(error_of([&] {
              m.add_clutch_damper("cd", "a", "", {{0.1, 10.0}}, {}, 1e4, 0.01);
          }).find("already used by element (clutch_damper)") != std::string::npos);
}

TEST_CASE("clutch damper in a network: Jacobian against finite differences per mode") {
    Model m;
    m.add_inertia("fly", 0.0707);
    m.add_inertia("input", 0.0047);
    m.set_speed("fly", 83.8);
    m.set_speed("input", 83.8);
    m.add_clutch_damper("clutch", "fly", "input", {{0.15, 11.5, 0.3, 0.01}, {0.4, 200.0, 1.0, 0.0}},
                        {}, 1e4, 0.05);
    Network net(m);
    const int n = net.num_states();
    REQUIRE(n == 4);
    // Twist 0.2 rad (drive main stage), relative speed 0.03 rad/s (inside the tanh knee).
    std::vector<double> y = {0.25, 0.05, 0.04, 0.01};
    for (int mode : {-2, -1, 0, 1, 2}) {
        net.modes()[0] = mode;
        std::vector<double> jac(n * n), fp(n), fm(n);
        net.jacobian(0.01, y.data(), jac.data(), n);
        for (int j = 0; j < n; ++j) {
            const double h = 1e-7;
            std::vector<double> yp = y, ym = y;
            yp[j] += h;
            ym[j] -= h;
            net.derivatives(0.01, yp.data(), fp.data());
            net.derivatives(0.01, ym.data(), fm.data());
            for (int i = 0; i < n; ++i) {
                double col = 1.0;
                for (int r = 0; r < n; ++r) col = std::max(col, std::abs(jac[j * n + r]));
                CHECK(jac[j * n + i] ==
                      doctest::Approx((fp[i] - fm[i]) / (2 * h)).epsilon(1e-6).scale(col));
            }
        }
    }
}

TEST_CASE("clutch damper: stage boundaries are located events with the stage modes") {
    // The twist is prescribed, delta = -0.5 + w t (DOF a against ground), so each crossing
    // time is known exactly; a free dummy DOF is the state CVODE integrates.
    Model m;
    m.add_inertia("a", 1.0);
    m.add_inertia("dummy", 1.0);
    const double w = 1.0;  // rad/s
    m.prescribe("a", -0.5, w, {});
    m.add_spring("hold", "dummy", "", 1.0, 0.0);
    m.add_clutch_damper("cd", "a", "", {{0.1, 10.0}, {0.3, 100.0}}, {{0.05, 10.0}, {0.2, 50.0}},
                        1e4, 0.01);
    SimulationOptions opt;
    opt.t_end = 1.0;
    opt.dt = 1e-2;
    const Solution sol = simulate(m, opt);
    REQUIRE(sol.ok());
    // delta = -0.5 + t crosses -0.2, -0.05, 0.1, 0.3 at t = 0.3, 0.45, 0.6, 0.8.
    const double expected_t[4] = {0.3, 0.45, 0.6, 0.8};
    const int to[4] = {-1, 0, 1, 2};
    REQUIRE(sol.events.size() == 4);
    for (size_t i = 0; i < 4; ++i) {
        // CVODE locates a root to ~100 eps * max(t, step): 1e-12 s leaves ample room.
        CHECK(std::abs(sol.events[i].t - expected_t[i]) < 1e-12);
        CHECK(sol.events[i].to_mode == to[i]);
        CHECK(sol.events[i].from_mode == to[i] - 1);
        CHECK(sol.events[i].rate == doctest::Approx(w));
    }
    // The mode channel starts in the coast end stop (delta = -0.5) and ends on the drive one.
    const size_t clutch = 1;  // element 0 is the spring "hold"
    CHECK(sol.element_names[clutch] == "cd");
    CHECK(sol.mode[clutch * sol.capacity] == -2);
    CHECK(sol.mode[clutch * sol.capacity + sol.capacity - 1] == 2);
}
