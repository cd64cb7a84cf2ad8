// CVODE integration against closed-form solutions.
#include <doctest/doctest.h>

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "gearcore/simulate.hpp"

using namespace gearcore;

TEST_CASE("damped SDOF under a harmonic load: steady amplitude and phase") {
    const double mass = 2.0, k = 8e4, c = 40.0, f0 = 10.0, w = 150.0;
    Model m;
    m.add_mass("x", mass);
    m.add_spring("s", "x", "", k, c);
    m.add_load("f", "x", 0.0, {{w, f0, 0.0}});
    SimulationOptions opt;
    opt.t_end = 2.0;  // zeta*wn = c/(2m) = 10 1/s: the transient is e^-20 ~ 2e-9 at 2 s
    opt.dt = 1e-4;
    opt.rtol = 1e-10;
    const Solution sol = simulate(m, opt);
    REQUIRE(sol.ok());
    const double amp = f0 / std::hypot(k - mass * w * w, c * w);
    const double lag = std::atan2(c * w, k - mass * w * w);
    double worst = 0.0;
    for (long i = sol.capacity - 2000; i < sol.capacity; ++i) {
        const double exact = amp * std::cos(w * sol.t[i] - lag);
        worst = std::max(worst, std::abs(sol.position[i] - exact));
    }
    // 1e-6 of the amplitude: rtol 1e-10 plus the decayed transient (~1e-9 relative).
    CHECK(worst < 1e-6 * amp);
    CHECK(sol.stats.steps > 0);
    CHECK(sol.stats.rhs_evals >= sol.stats.steps);
}

TEST_CASE("output grid validation") {
    Model m;
    m.add_mass("x", 1.0);
    SimulationOptions opt;
    opt.t_end = 1.0;
    opt.dt = 0.3;
    CHECK_THROWS_AS(simulate(m, opt), std::invalid_argument);
    opt.dt = 0.0;
    CHECK_THROWS_AS(simulate(m, opt), std::invalid_argument);
    opt.dt = 2.0;
    CHECK_THROWS_AS(simulate(m, opt), std::invalid_argument);
    CHECK(output_samples(0.0, 1.0, 1e-4) == 10001);
    CHECK(output_samples(0.0, 0.3, 0.1) == 4);  // 0.3/0.1 = 2.9999999999999996
}

TEST_CASE("the default step budget scales with the simulated time") {
    CHECK(default_max_steps(0.0, 1.0) == 5000000);
    CHECK(default_max_steps(2.0, 2.5) == 2500000);
    CHECK(default_max_steps(0.0, 0.01) == 500000);  // at least
    CHECK(default_max_steps(0.0, 1e300) == std::numeric_limits<long>::max() / 2);
    Model m;
    m.add_mass("x", 1.0);
    m.add_spring("s", "x", "", 1e4, 1.0);
    m.set_initial("x", 1e-3, std::nullopt);
    SimulationOptions opt;
    CHECK(opt.max_steps == 0);  // the default
    opt.t_end = 0.01;
    opt.dt = 1e-3;
    CHECK(simulate(m, opt).status == 0);
    opt.max_steps = -1;
    CHECK_THROWS_AS(simulate(m, opt), std::invalid_argument);
}

TEST_CASE("too few steps: failure status with the partial solution kept") {
    Model m;
    m.add_mass("x", 1.0);
    m.add_spring("s", "x", "", 1e4, 1.0);
    m.set_initial("x", 1e-3, std::nullopt);
    SimulationOptions opt;
    opt.t_end = 1.0;
    opt.dt = 1e-3;
    opt.max_steps = 50;
    const Solution sol = simulate(m, opt);
    CHECK(sol.status == kTooManySteps);
    CHECK(sol.flag_name == "CV_TOO_MUCH_WORK");
    CHECK(sol.filled >= 1);
    CHECK(sol.filled < sol.capacity);
    CHECK(sol.t_reached > 0.0);
    CHECK(sol.t_reached < 1.0);
}

TEST_CASE("a CVODE failure reports its flag name (and, under LeakSanitizer, frees it)") {
    // A load that overflows to inf: every step attempt sees a non-finite right-hand side
    // (recoverable), until CVODE gives up. CVodeGetReturnFlagName's string is the
    // caller's to free: this run leaked it on every failure before (issue #21).
    Model m;
    m.add_mass("x", 1.0);
    m.add_spring("s", "x", "", 1e4, 1.0);
    m.add_load("f", "x", 0.0, {{10.0, 1e308, 0.0}, {10.0, 1e308, 0.0}});
    SimulationOptions opt;
    opt.t_end = 1.0;
    opt.dt = 1e-3;
    const Solution sol = simulate(m, opt);
    CHECK_FALSE(sol.ok());
    CHECK(sol.flag_name.rfind("CV_", 0) == 0);
    CHECK(sol.flag_name != "CV_TOO_MUCH_WORK");
    CHECK(sol.message.find("non-finite") != std::string::npos);
}

TEST_CASE("output_bytes_per_sample is what Solution::allocate takes per sample") {
    gearcore::Solution s;
    const long samples = 7;
    s.allocate(samples, 3, 2);
    const double doubles = static_cast<double>(
        s.t.size() + s.position.size() + s.velocity.size() + s.acceleration.size() +
        s.acceleration_square_integral.size() + s.reaction.size() + s.force.size());
    const double bytes = 8.0 * doubles + static_cast<double>(s.mode.size());
    CHECK(gearcore::output_bytes_per_sample(3, 2) * samples == bytes);
    CHECK(gearcore::output_bytes_per_sample(0, 0) == 8.0);  // the time alone
}

TEST_CASE("kSolverStatsFields names every SolverStats field, in order") {
    gearcore::SolverStats s;
    long value = 1;
    for (const auto& field : gearcore::kSolverStatsFields) s.*field.member = value++;
    CHECK(s.steps == 1);
    CHECK(s.rhs_evals == 2);
    CHECK(s.reinitializations == 8);
    CHECK(std::string(gearcore::kSolverStatsFields[0].name) == "steps");
    CHECK(std::string(gearcore::kSolverStatsFields[7].name) == "reinitializations");
}

TEST_CASE("deviation states: the initial conditions and the output minus the nominal motion") {
    // A free DOF on a nominal motion with acceleration, one prescribed, one free at rest.
    gearcore::Model m;
    m.add_inertia("crank", 1.0);
    m.add_inertia("input", 0.1);
    m.add_inertia("gear", 0.01);
    m.prescribe("crank", 0.5, 80.0, {});
    m.set_speed("input", 80.0, 2.0, 0.25);
    m.set_initial("input", 0.26, 79.0);
    m.set_initial("gear", std::nullopt, 0.5);
    m.add_spring("shaft", "crank", "input", 1e3, 1.0);
    m.add_spring("mount", "gear", "", 1e2, 0.1);
    const double t0 = 0.3;
    const std::vector<double> y0 = gearcore::initial_deviation_state(m, t0);
    REQUIRE(y0.size() == 4);  // input, gear positions; then their velocities
    const double nominal_position = 0.25 + t0 * (80.0 + 0.5 * 2.0 * t0);
    CHECK(y0[0] == 0.26 - nominal_position);
    CHECK(y0[1] == 0.0);  // no initial position: on the nominal motion
    CHECK(y0[2] == 79.0 - (80.0 + 2.0 * t0));
    CHECK(y0[3] == 0.5);

    gearcore::SimulationOptions opt;
    opt.t0 = t0;
    opt.t_end = t0 + 0.1;
    opt.dt = 0.01;
    const gearcore::Solution sol = gearcore::simulate(m, opt);
    REQUIRE(sol.status == 0);
    // The last sample's absolute signals back to deviations: the solver's final state.
    const long k = sol.filled - 1;
    const auto at = [&](const std::vector<double>& channel, int dof) {
        return channel[static_cast<size_t>(dof) * static_cast<size_t>(sol.capacity) +
                       static_cast<size_t>(k)];
    };
    std::vector<double> y = {at(sol.position, 1), at(sol.position, 2), at(sol.velocity, 1),
                             at(sol.velocity, 2)};
    gearcore::subtract_nominal_motion(m, sol.t[static_cast<size_t>(k)], y.data());
    for (size_t i = 0; i < y.size(); ++i)
        CHECK(y[i] == doctest::Approx(sol.final_state[i]).epsilon(1e-12).scale(1e-9));
}
