// The C API (gearcore_c.h) through the shared library gearcore::c, as a C program uses
// it: results against closed forms, and every error path returning a code and a message
// instead of crashing.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "gearcore/elements/gear_mesh.hpp"
#include "gearcore/gearcore_c.h"
#include "gearcore/model.hpp"
#include "gearcore/simulate.hpp"

namespace {

const double kPi = 3.14159265358979323846;

bool contains(const char* text, const std::string& part) {
    return std::string(text).find(part) != std::string::npos;
}

// An undamped mass on a spring to ground under a constant force, from rest:
// x(t) = F/k (1 - cos(w t)), w = sqrt(k/m).
gearcore_model* step_loaded_oscillator(double mass, double k, double force) {
    gearcore_model* m = nullptr;
    REQUIRE(gearcore_model_create(&m) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_mass(m, "x", mass, nullptr) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_spring(m, "s", "x", nullptr, k, 0.0, 1.0, 1.0) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_load(m, "f", "x", force, 0, nullptr) == GEARCORE_OK);
    return m;
}

}  // namespace

TEST_CASE("C API: a step-loaded oscillator follows its closed form") {
    const double mass = 2.0, k = 8e4, force = 10.0;
    const double w = std::sqrt(k / mass), amp = force / k;
    gearcore_model* m = step_loaded_oscillator(mass, k, force);
    gearcore_options opt;
    REQUIRE(gearcore_options_init(&opt) == GEARCORE_OK);
    opt.t_end = 0.5;
    opt.dt = 1e-3;
    opt.rtol = 1e-10;
    gearcore_solution* sol = nullptr;
    REQUIRE(gearcore_simulate(m, &opt, &sol) == GEARCORE_OK);
    // The solution does not depend on the model handle any more.
    REQUIRE(gearcore_model_free(m) == GEARCORE_OK);

    long n = 0;
    REQUIRE(gearcore_solution_num_samples(sol, &n) == GEARCORE_OK);
    CHECK(n == 501);
    const double *t = nullptr, *x = nullptr, *v = nullptr, *a = nullptr;
    REQUIRE(gearcore_solution_times(sol, &t) == GEARCORE_OK);
    REQUIRE(gearcore_solution_signal(sol, "x", GEARCORE_POSITION, &x) == GEARCORE_OK);
    REQUIRE(gearcore_solution_signal(sol, "x", GEARCORE_VELOCITY, &v) == GEARCORE_OK);
    REQUIRE(gearcore_solution_signal(sol, "x", GEARCORE_ACCELERATION, &a) == GEARCORE_OK);
    double wx = 0.0, wv = 0.0, wa = 0.0;
    for (long i = 0; i < n; ++i) {
        wx = std::max(wx, std::abs(x[i] - amp * (1.0 - std::cos(w * t[i]))));
        wv = std::max(wv, std::abs(v[i] - amp * w * std::sin(w * t[i])));
        wa = std::max(wa, std::abs(a[i] - amp * w * w * std::cos(w * t[i])));
    }
    // 1e-6 of each amplitude: rtol 1e-10 over ~32 periods, as the core's SDOF tests.
    CHECK(wx < 1e-6 * amp);
    CHECK(wv < 1e-6 * amp * w);
    CHECK(wa < 1e-6 * amp * w * w);

    const double* f = nullptr;
    REQUIRE(gearcore_solution_force(sol, "s", &f) == GEARCORE_OK);
    CHECK(std::abs(f[250] - k * x[250]) <= 1e-12 * k * amp);  // f = k x exactly

    gearcore_stats stats;
    REQUIRE(gearcore_solution_stats(sol, &stats) == GEARCORE_OK);
    CHECK(stats.steps > 0);
    CHECK(stats.rhs_evals >= stats.steps);
    int flag = -1;
    double reached = 0.0;
    REQUIRE(gearcore_solution_status(sol, &flag, &reached) == GEARCORE_OK);
    CHECK(flag == 0);
    CHECK(reached == doctest::Approx(0.5).epsilon(1e-12));
    CHECK(gearcore_solution_free(sol) == GEARCORE_OK);
}

TEST_CASE("C API: exact RMS and rattle index of prescribed harmonics") {
    // Two prescribed DOFs q_i = A_i cos(w_i t): acceleration RMS A_i w_i^2 / sqrt(2) over
    // whole periods of both (0.2 s = 8 and 20 periods), a free DOF to make it simulable.
    const double a1 = 2e-3, w1 = 2 * kPi * 40.0, a2 = 5e-4, w2 = 2 * kPi * 100.0;
    gearcore_model* m = nullptr;
    REQUIRE(gearcore_model_create(&m) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_inertia(m, "ref", 1.0, nullptr) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_inertia(m, "gear", 1.0, nullptr) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_inertia(m, "free", 1.0, nullptr) == GEARCORE_OK);
    const double h1[3] = {w1, a1, 0.0}, h2[3] = {w2, a2, 0.3};
    REQUIRE(gearcore_model_prescribe(m, "ref", 0.0, 10.0, 1, h1) == GEARCORE_OK);
    REQUIRE(gearcore_model_prescribe(m, "gear", 0.0, 0.0, 1, h2) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_spring(m, "s", "free", "ref", 100.0, 1.0, 1.0, 1.0) == GEARCORE_OK);
    gearcore_options opt;
    gearcore_options_init(&opt);
    opt.t_end = 0.4;
    opt.dt = 1e-3;  // coarse: the RMS comes from the step quadrature, not the samples
    gearcore_solution* sol = nullptr;
    REQUIRE(gearcore_simulate(m, &opt, &sol) == GEARCORE_OK);
    double rms = 0.0, ri = 0.0;
    REQUIRE(gearcore_solution_rms(sol, "ref", 0.1, 0.3, &rms) == GEARCORE_OK);
    // 1e-8: the quadrature of a prescribed (exactly known) acceleration.
    CHECK(rms == doctest::Approx(a1 * w1 * w1 / std::sqrt(2.0)).epsilon(1e-8));
    REQUIRE(gearcore_solution_rattle_index(sol, "gear", "ref", 0.1, 0.3, &ri) == GEARCORE_OK);
    CHECK(ri == doctest::Approx((a2 * w2 * w2) / (a1 * w1 * w1)).epsilon(1e-8));
    gearcore_solution_free(sol);
    gearcore_model_free(m);
}

TEST_CASE("C API: events of a mass flying between two walls at the closed-form times") {
    // A mass at v0 from the middle of a gap b to ground: the first contact at
    // t = (b/2)/v0 on the +1 flank, approached at v0.
    const double v0 = 1.0, b = 0.02;
    gearcore_model* m = nullptr;
    REQUIRE(gearcore_model_create(&m) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_mass(m, "x", 0.5, nullptr) == GEARCORE_OK);
    REQUIRE(gearcore_model_set_initial(m, "x", 0, 0.0, 1, v0) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_clearance(m, "walls", "x", "", 1e7, b, 0.0, 1.0, 1.0,
                                         GEARCORE_LAW_ELASTOBACKLASH) == GEARCORE_OK);
    gearcore_options opt;
    gearcore_options_init(&opt);
    opt.t_end = 0.015;
    opt.dt = 1e-4;
    opt.rtol = 1e-10;
    gearcore_solution* sol = nullptr;
    REQUIRE(gearcore_simulate(m, &opt, &sol) == GEARCORE_OK);
    long n = 0;
    REQUIRE(gearcore_solution_num_events(sol, &n) == GEARCORE_OK);
    REQUIRE(n >= 2);  // the impact and the separation after a half period of ~0.7 ms
    int walls = -1;
    REQUIRE(gearcore_solution_element_index(sol, "walls", &walls) == GEARCORE_OK);
    gearcore_event e;
    REQUIRE(gearcore_solution_event(sol, 0, &e) == GEARCORE_OK);
    CHECK(e.element == walls);
    CHECK(e.from_mode == 0);
    CHECK(e.to_mode == 1);
    // 1e-8 s and 1e-8 relative: located roots at rtol 1e-10 (the core's impact tests).
    CHECK(std::abs(e.t - 0.5 * b / v0) < 1e-8);
    CHECK(e.rate == doctest::Approx(v0).epsilon(1e-8));
    REQUIRE(gearcore_solution_event(sol, 1, &e) == GEARCORE_OK);
    CHECK(e.from_mode == 1);
    CHECK(e.to_mode == 0);
    CHECK(gearcore_solution_event(sol, n, &e) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "index must lie in [0, "));
    CHECK(gearcore_solution_event(sol, -1, &e) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(gearcore_solution_event(sol, 0, nullptr) == GEARCORE_ERROR_NULL_POINTER);
    CHECK(gearcore_solution_element_index(sol, "nope", &walls) == GEARCORE_ERROR_INVALID_ARGUMENT);
    gearcore_solution_free(sol);
    gearcore_model_free(m);
}

TEST_CASE("C API: a solver failure returns the partial solution and the CVODE flag") {
    gearcore_model* m = step_loaded_oscillator(1.0, 1e4, 1.0);
    gearcore_options opt;
    gearcore_options_init(&opt);
    opt.t_end = 1.0;
    opt.dt = 1e-3;
    opt.max_steps = 20;
    gearcore_solution* sol = nullptr;
    CHECK(gearcore_simulate(m, &opt, &sol) == GEARCORE_ERROR_INTEGRATION);
    CHECK(contains(gearcore_last_error(), "CV_TOO_MUCH_WORK"));
    REQUIRE(sol != nullptr);
    long n = 0;
    int flag = 0;
    double reached = 1.0;
    CHECK(gearcore_solution_num_samples(sol, &n) == GEARCORE_OK);
    CHECK(gearcore_solution_status(sol, &flag, &reached) == GEARCORE_OK);
    CHECK(flag == GEARCORE_FLAG_TOO_MUCH_WORK);
    CHECK(reached < 1.0);
    CHECK(n < 1001);
    CHECK(gearcore_solution_free(sol) == GEARCORE_OK);
    gearcore_model_free(m);
}

namespace {

struct Progress {
    int calls = 0;
    double last_t = -1.0;
    bool increasing = true;
    double stop_after = 1e300;  // s of simulated time
};

int record_progress(double t, void* user_data) {
    auto* p = static_cast<Progress*>(user_data);
    ++p->calls;
    p->increasing = p->increasing && t > p->last_t;
    p->last_t = t;
    return t > p->stop_after ? 1 : 0;
}

}  // namespace

TEST_CASE("C API: a poll callback sees the progress and can stop the run") {
    gearcore_model* m = step_loaded_oscillator(1.0, 1e4, 1.0);
    gearcore_options opt;
    gearcore_options_init(&opt);
    opt.t_end = 1.0;
    opt.dt = 1e-3;
    opt.max_step = 1e-4;  // 10 000 steps: about 50 polls
    gearcore_solution* plain = nullptr;
    REQUIRE(gearcore_simulate(m, &opt, &plain) == GEARCORE_OK);

    // Never stopping: the same run as without a callback, bit for bit.
    Progress watch;
    gearcore_solution* polled = nullptr;
    REQUIRE(gearcore_simulate_polled(m, &opt, record_progress, &watch, &polled) == GEARCORE_OK);
    CHECK(watch.calls >= 40);
    CHECK(watch.increasing);
    CHECK(watch.last_t < 1.0);
    const double *a = nullptr, *b = nullptr;
    REQUIRE(gearcore_solution_signal(plain, "x", GEARCORE_POSITION, &a) == GEARCORE_OK);
    REQUIRE(gearcore_solution_signal(polled, "x", GEARCORE_POSITION, &b) == GEARCORE_OK);
    bool same = true;
    for (long i = 0; i < 1001; ++i) same = same && a[i] == b[i];
    CHECK(same);

    // Stopping once past 0.3 s: the partial solution, flagged.
    Progress stop;
    stop.stop_after = 0.3;
    gearcore_solution* part = nullptr;
    CHECK(gearcore_simulate_polled(m, &opt, record_progress, &stop, &part) == GEARCORE_INTERRUPTED);
    CHECK(contains(gearcore_last_error(), "stopped by the poll callback at t="));
    REQUIRE(part != nullptr);
    int flag = 0;
    double reached = 0.0;
    long n = 0;
    CHECK(gearcore_solution_status(part, &flag, &reached) == GEARCORE_OK);
    CHECK(flag == GEARCORE_FLAG_INTERRUPTED);
    CHECK(reached > 0.3);
    CHECK(reached < 0.4);
    CHECK(reached == stop.last_t);
    CHECK(gearcore_solution_num_samples(part, &n) == GEARCORE_OK);
    CHECK(n > 300);
    CHECK(n < 1001);
    const double* c = nullptr;
    REQUIRE(gearcore_solution_signal(part, "x", GEARCORE_POSITION, &c) == GEARCORE_OK);
    bool prefix = true;
    for (long i = 0; i < n; ++i) prefix = prefix && c[i] == a[i];
    CHECK(prefix);  // what was computed is the full run's

    // No callback: gearcore_simulate.
    gearcore_solution* none = nullptr;
    CHECK(gearcore_simulate_polled(m, &opt, nullptr, nullptr, &none) == GEARCORE_OK);
    CHECK(gearcore_simulate_polled(m, &opt, record_progress, &watch, nullptr) ==
          GEARCORE_ERROR_NULL_POINTER);
    CHECK(std::string(gearcore_status_name(GEARCORE_INTERRUPTED)) == "GEARCORE_INTERRUPTED");
    for (gearcore_solution* s : {plain, polled, part, none}) gearcore_solution_free(s);
    gearcore_model_free(m);
}

TEST_CASE("C API: NULL pointers are codes, not crashes") {
    CHECK(gearcore_model_create(nullptr) == GEARCORE_ERROR_NULL_POINTER);
    CHECK(contains(gearcore_last_error(), "gearcore_model_create: out is NULL"));
    CHECK(gearcore_model_add_inertia(nullptr, "a", 1.0, nullptr) == GEARCORE_ERROR_NULL_POINTER);
    CHECK(contains(gearcore_last_error(), "model is NULL"));
    CHECK(gearcore_options_init(nullptr) == GEARCORE_ERROR_NULL_POINTER);
    CHECK(gearcore_model_free(nullptr) == GEARCORE_OK);  // as free(NULL)
    CHECK(gearcore_solution_free(nullptr) == GEARCORE_OK);

    gearcore_model* m = nullptr;
    REQUIRE(gearcore_model_create(&m) == GEARCORE_OK);
    CHECK(gearcore_model_add_inertia(m, nullptr, 1.0, nullptr) == GEARCORE_ERROR_NULL_POINTER);
    CHECK(contains(gearcore_last_error(), "name is NULL"));
    REQUIRE(gearcore_model_add_inertia(m, "a", 1.0, nullptr) == GEARCORE_OK);
    CHECK(gearcore_model_add_spring(m, "s", nullptr, "", 1.0, 0.0, 1.0, 1.0) ==
          GEARCORE_ERROR_NULL_POINTER);
    CHECK(gearcore_model_add_load(m, "l", "a", 0.0, 2, nullptr) == GEARCORE_ERROR_NULL_POINTER);
    CHECK(contains(gearcore_last_error(), "harmonics is NULL"));
    CHECK(gearcore_model_num_dofs(m, nullptr) == GEARCORE_ERROR_NULL_POINTER);
    gearcore_options opt;
    gearcore_options_init(&opt);
    gearcore_solution* sol = nullptr;
    CHECK(gearcore_simulate(m, nullptr, &sol) == GEARCORE_ERROR_NULL_POINTER);
    CHECK(sol == nullptr);
    CHECK(gearcore_simulate(m, &opt, nullptr) == GEARCORE_ERROR_NULL_POINTER);
    opt.t_end = 0.01;
    opt.dt = 1e-3;
    REQUIRE(gearcore_simulate(m, &opt, &sol) == GEARCORE_OK);
    CHECK(gearcore_solution_times(sol, nullptr) == GEARCORE_ERROR_NULL_POINTER);
    CHECK(gearcore_solution_signal(sol, nullptr, GEARCORE_POSITION, nullptr) ==
          GEARCORE_ERROR_NULL_POINTER);
    CHECK(gearcore_solution_rms(sol, "a", 0.0, 0.01, nullptr) == GEARCORE_ERROR_NULL_POINTER);
    CHECK(gearcore_solution_stats(sol, nullptr) == GEARCORE_ERROR_NULL_POINTER);
    CHECK(gearcore_solution_times(nullptr, nullptr) == GEARCORE_ERROR_NULL_POINTER);
    gearcore_solution_free(sol);
    gearcore_model_free(m);
}

TEST_CASE("C API: bad handles are detected before they are touched") {
    gearcore_model* m = nullptr;
    REQUIRE(gearcore_model_create(&m) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_inertia(m, "a", 1.0, nullptr) == GEARCORE_OK);
    gearcore_options opt;
    gearcore_options_init(&opt);
    opt.t_end = 0.01;
    opt.dt = 1e-3;
    gearcore_solution* sol = nullptr;
    REQUIRE(gearcore_simulate(m, &opt, &sol) == GEARCORE_OK);

    // Another kind of handle.
    auto* as_model = reinterpret_cast<gearcore_model*>(sol);
    auto* as_solution = reinterpret_cast<gearcore_solution*>(m);
    CHECK(gearcore_model_add_inertia(as_model, "b", 1.0, nullptr) == GEARCORE_ERROR_BAD_HANDLE);
    CHECK(contains(gearcore_last_error(), "is not a live gearcore_model"));
    long n = 0;
    CHECK(gearcore_solution_num_samples(as_solution, &n) == GEARCORE_ERROR_BAD_HANDLE);
    CHECK(gearcore_model_free(as_model) == GEARCORE_ERROR_BAD_HANDLE);
    CHECK(gearcore_solution_free(as_solution) == GEARCORE_ERROR_BAD_HANDLE);

    // Never created: any other address.
    double not_a_handle[8] = {0.0};
    auto* fake = reinterpret_cast<gearcore_model*>(not_a_handle);
    CHECK(gearcore_model_add_inertia(fake, "b", 1.0, nullptr) == GEARCORE_ERROR_BAD_HANDLE);
    gearcore_solution* none = sol;
    CHECK(gearcore_simulate(fake, &opt, &none) == GEARCORE_ERROR_BAD_HANDLE);
    CHECK(none == nullptr);  // *out is cleared on every error but an integration failure
    REQUIRE(gearcore_solution_free(sol) == GEARCORE_OK);

    // Already freed, and freed twice.
    gearcore_solution* sol2 = nullptr;
    REQUIRE(gearcore_simulate(m, &opt, &sol2) == GEARCORE_OK);
    REQUIRE(gearcore_solution_free(sol2) == GEARCORE_OK);
    REQUIRE(gearcore_model_free(m) == GEARCORE_OK);
    CHECK(gearcore_model_add_inertia(m, "b", 1.0, nullptr) == GEARCORE_ERROR_BAD_HANDLE);
    CHECK(gearcore_model_free(m) == GEARCORE_ERROR_BAD_HANDLE);
    CHECK(gearcore_solution_num_samples(sol2, &n) == GEARCORE_ERROR_BAD_HANDLE);
    CHECK(gearcore_solution_free(sol2) == GEARCORE_ERROR_BAD_HANDLE);
    CHECK(contains(gearcore_last_error(), "gearcore_solution_free"));
}

TEST_CASE("C API: bad parameters name the argument and the value") {
    gearcore_model* m = nullptr;
    REQUIRE(gearcore_model_create(&m) == GEARCORE_OK);
    int index = -7;
    CHECK(gearcore_model_add_inertia(m, "a", -1.0, &index) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "inertia"));
    CHECK(contains(gearcore_last_error(), "-1"));
    CHECK(index == -7);  // out-pointers untouched on an error
    CHECK(gearcore_model_add_inertia(m, "a", std::nan(""), nullptr) ==
          GEARCORE_ERROR_INVALID_ARGUMENT);
    REQUIRE(gearcore_model_add_inertia(m, "a", 1.0, &index) == GEARCORE_OK);
    CHECK(index == 0);
    REQUIRE(gearcore_model_add_inertia(m, "b", 2.0, &index) == GEARCORE_OK);
    CHECK(index == 1);
    CHECK(gearcore_model_add_inertia(m, "a", 1.0, nullptr) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "already used"));
    CHECK(gearcore_model_add_spring(m, "s", "a", "nope", 1.0, 0.0, 1.0, 1.0) ==
          GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "unknown DOF 'nope'"));
    CHECK(gearcore_model_add_clearance(m, "c", "a", "b", 1e6, 1e-3, 0.0, 1.0, 1.0, 7) ==
          GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "law"));
    CHECK(contains(gearcore_last_error(), "7"));
    CHECK(gearcore_model_add_clearance(m, "c", "a", "b", 1e6, -1e-3, 0.0, 1.0, 1.0,
                                       GEARCORE_LAW_KELVIN_VOIGT) ==
          GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "backlash"));
    CHECK(gearcore_model_add_load(m, "l", "a", 0.0, -1, nullptr) ==
          GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "n_harmonics must be >= 0, got -1"));
    const double bad_stage[4] = {-0.1, 10.0, 0.0, 0.0};
    CHECK(gearcore_model_add_clutch_damper(m, "cd", "a", "b", 1, bad_stage, 0, nullptr, 1e4, 1e-3,
                                           1.0, 1.0) == GEARCORE_ERROR_INVALID_ARGUMENT);
    const double stage[4] = {0.1, 10.0, 0.5, 0.0};
    CHECK(gearcore_model_add_clutch_damper(m, "cd", "a", "b", 1, stage, 0, nullptr, 1e4, 1e-3, 1.0,
                                           1.0) == GEARCORE_OK);
    const double order[3] = {0.0, 1.0, 0.0};
    CHECK(gearcore_model_add_angle_load(m, "al", "b", "a", 0.0, 1, order) ==
          GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "order"));
    CHECK(gearcore_model_dof_index(m, "zzz", &index) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(gearcore_model_set_initial(m, "zzz", 1, 0.0, 0, 0.0) == GEARCORE_ERROR_INVALID_ARGUMENT);

    gearcore_options opt;
    gearcore_options_init(&opt);
    gearcore_solution* sol = nullptr;
    opt.atol = -1.0;
    CHECK(gearcore_simulate(m, &opt, &sol) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "options.atol"));
    gearcore_options_init(&opt);
    opt.method = 5;
    CHECK(gearcore_simulate(m, &opt, &sol) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "options.method"));
    gearcore_options_init(&opt);
    opt.rtol = 0.0;
    CHECK(gearcore_simulate(m, &opt, &sol) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "rtol"));
    gearcore_options_init(&opt);
    opt.dt = 0.3;
    CHECK(gearcore_simulate(m, &opt, &sol) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "multiple of dt"));
    gearcore_options_init(&opt);
    opt.dt = 1e-12;  // 1e12 samples: refused before anything is allocated
    CHECK(gearcore_simulate(m, &opt, &sol) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "max_output_bytes"));
    CHECK(sol == nullptr);

    // An incomplete model: every DOF prescribed.
    gearcore_model* empty = nullptr;
    REQUIRE(gearcore_model_create(&empty) == GEARCORE_OK);
    gearcore_options_init(&opt);
    CHECK(gearcore_simulate(empty, &opt, &sol) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "no DOFs"));
    gearcore_model_free(empty);

    // Queries on a solution.
    opt.t_end = 0.01;
    opt.dt = 1e-3;
    REQUIRE(gearcore_simulate(m, &opt, &sol) == GEARCORE_OK);
    const double* data = nullptr;
    double value = 0.0;
    CHECK(gearcore_solution_signal(sol, "zzz", GEARCORE_POSITION, &data) ==
          GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "unknown DOF 'zzz' (known: a, b)"));
    CHECK(gearcore_solution_signal(sol, "a", 9, &data) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(gearcore_solution_force(sol, "zzz", &data) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(data == nullptr);
    CHECK(gearcore_solution_rms(sol, "a", 0.0, 0.5, &value) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "inside the computed samples"));
    CHECK(gearcore_solution_rms(sol, "a", 0.005, 0.0051, &value) ==
          GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "fewer than two samples"));
    gearcore_solution_free(sol);
    opt.exact_rms = 0;
    REQUIRE(gearcore_simulate(m, &opt, &sol) == GEARCORE_OK);
    CHECK(gearcore_solution_rms(sol, "a", 0.0, 0.01, &value) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "exact_rms"));
    CHECK(value == 0.0);
    gearcore_solution_free(sol);
    gearcore_model_free(m);
}

TEST_CASE("C API: the last error is per thread and kept across successful calls") {
    gearcore_model* m = nullptr;
    REQUIRE(gearcore_model_create(&m) == GEARCORE_OK);
    CHECK(gearcore_model_add_mass(m, "x", 0.0, nullptr) == GEARCORE_ERROR_INVALID_ARGUMENT);
    const std::string mine = gearcore_last_error();
    CHECK(contains(mine.c_str(), "gearcore_model_add_mass"));
    REQUIRE(gearcore_model_add_mass(m, "x", 1.0, nullptr) == GEARCORE_OK);
    CHECK(mine == gearcore_last_error());

    std::string other_before, other_after;
    std::thread worker([&] {
        other_before = gearcore_last_error();
        gearcore_model_create(nullptr);
        other_after = gearcore_last_error();
    });
    worker.join();
    CHECK(other_before.empty());
    CHECK(contains(other_after.c_str(), "gearcore_model_create"));
    CHECK(mine == gearcore_last_error());
    gearcore_model_free(m);
}

TEST_CASE("C API: one model simulated by two threads at once gives the same result") {
    gearcore_model* m = step_loaded_oscillator(1.0, 1e4, 1.0);
    gearcore_options opt;
    gearcore_options_init(&opt);
    opt.t_end = 0.2;
    opt.dt = 1e-3;
    gearcore_solution* sols[2] = {nullptr, nullptr};
    int codes[2] = {-1, -1};
    std::vector<std::thread> threads;
    for (int i = 0; i < 2; ++i)
        threads.emplace_back([&, i] { codes[i] = gearcore_simulate(m, &opt, &sols[i]); });
    for (std::thread& th : threads) th.join();
    REQUIRE(codes[0] == GEARCORE_OK);
    REQUIRE(codes[1] == GEARCORE_OK);
    const double *x0 = nullptr, *x1 = nullptr;
    REQUIRE(gearcore_solution_signal(sols[0], "x", GEARCORE_POSITION, &x0) == GEARCORE_OK);
    REQUIRE(gearcore_solution_signal(sols[1], "x", GEARCORE_POSITION, &x1) == GEARCORE_OK);
    bool same = true;
    for (int i = 0; i < 201; ++i) same = same && x0[i] == x1[i];
    CHECK(same);  // bit for bit: no shared mutable state between runs
    gearcore_solution_free(sols[0]);
    gearcore_solution_free(sols[1]);
    gearcore_model_free(m);
}

TEST_CASE("C API: version and status names") {
    CHECK(gearcore_api_version() == GEARCORE_C_API_VERSION);
    CHECK(std::string(gearcore_version()).size() > 0);
    CHECK(std::string(gearcore_status_name(GEARCORE_OK)) == "GEARCORE_OK");
    CHECK(std::string(gearcore_status_name(GEARCORE_ERROR_BAD_HANDLE)) ==
          "GEARCORE_ERROR_BAD_HANDLE");
    CHECK(std::string(gearcore_status_name(GEARCORE_ERROR_INTEGRATION)) ==
          "GEARCORE_ERROR_INTEGRATION");
    CHECK(std::string(gearcore_status_name(-42)) == "unknown gearcore status");
}

namespace {

// A loaded gear pair with a rectangular-wave mesh (contact ratio 1.6), one tooth defect
// (a pit of 8 um over 30-60 % of the path of contact), a pinion tooth error and a lateral
// pinion DOF: through the C API.
struct MeshArrays {
    double knots[2] = {0.0, 1.6 * 2.0 * M_PI / 20.0};
    double stiffness[4] = {2e8, 0.0, 0.0, 0.0};
    double pinion_errors[20] = {};
    gearcore_tooth_defect defect{0, 3, 4e-3, 0.0, 8e-6, 0.3, 0.6};
    MeshArrays() { pinion_errors[7] = 5e-6; }
};

void fill_mesh(gearcore_gear_mesh& g, const MeshArrays& a) {
    REQUIRE(gearcore_gear_mesh_init(&g) == GEARCORE_OK);
    g.base_radius_pinion = 0.03;
    g.base_radius_gear = 0.0465;
    g.teeth_pinion = 20;
    g.teeth_gear = 31;
    g.n_segments = 1;
    g.knots = a.knots;
    g.stiffness = a.stiffness;
    g.backlash = 1e-4;
    g.damping = 400.0;
    g.n_pinion_errors = 20;
    g.pinion_errors = a.pinion_errors;
    g.n_defects = 1;
    g.defects = &a.defect;
    g.face_width = 0.02;
}

gearcore_model* loaded_pair_c(const gearcore_gear_mesh& g) {
    gearcore_model* m = nullptr;
    REQUIRE(gearcore_model_create(&m) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_inertia(m, "pinion", 2e-3, nullptr) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_inertia(m, "gear", 5e-3, nullptr) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_mass(m, "pinion_y", 2.0, nullptr) == GEARCORE_OK);
    REQUIRE(gearcore_model_set_speed(m, "pinion", 100.0, 0.0, 0.0) == GEARCORE_OK);
    REQUIRE(gearcore_model_set_speed(m, "gear", 100.0 * 20.0 / 31.0, 0.0, 0.0) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_spring(m, "bearing", "pinion_y", nullptr, 5e8, 300.0, 1.0, 1.0) ==
            GEARCORE_OK);
    REQUIRE(gearcore_model_add_load(m, "drive", "pinion", 20.0, 0, nullptr) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_load(m, "brake", "gear", -31.0, 0, nullptr) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_gear_mesh(m, "mesh", "pinion", "gear", "pinion_y", nullptr, &g) ==
            GEARCORE_OK);
    return m;
}

}  // namespace

TEST_CASE("C API: a gear mesh equals the C++ core's, bit for bit") {
    // Lumped, then geometric (contact starting 5 mm from the pinion's base tangency point).
    for (const bool geometric : {false, true}) {
        MeshArrays arrays;
        gearcore_gear_mesh g;
        fill_mesh(g, arrays);
        g.geometric = geometric ? 1 : 0;
        g.pressure_angle = 20.0 * M_PI / 180.0;
        g.contact_start = 0.005;
        gearcore_model* cm = loaded_pair_c(g);

        gearcore::Model m;  // the same model through the C++ API
        m.add_inertia("pinion", 2e-3);
        m.add_inertia("gear", 5e-3);
        m.add_mass("pinion_y", 2.0);
        m.set_speed("pinion", 100.0);
        m.set_speed("gear", 100.0 * 20.0 / 31.0);
        m.add_spring("bearing", "pinion_y", "", 5e8, 300.0);
        m.add_load("drive", "pinion", 20.0, {});
        m.add_load("brake", "gear", -31.0, {});
        gearcore::GearMeshSpec s;
        s.base_radius_pinion = 0.03;
        s.base_radius_gear = 0.0465;
        s.teeth_pinion = 20;
        s.teeth_gear = 31;
        s.profile.knots = {arrays.knots[0], arrays.knots[1]};
        s.profile.stiffness = {{2e8, 0.0, 0.0, 0.0}};
        s.profile.error = {{0.0, 0.0, 0.0, 0.0}};
        s.backlash = 1e-4;
        s.damping = 400.0;
        s.pinion_errors.assign(arrays.pinion_errors, arrays.pinion_errors + 20);
        s.defects = {{false, 3, 4e-3, 0.0, 8e-6, 0.3, 0.6}};
        s.face_width = 0.02;
        s.geometric = geometric;
        s.pressure_angle = g.pressure_angle;
        s.contact_start = g.contact_start;
        m.add_gear_mesh("mesh", "pinion", "gear", s, "pinion_y", "");

        gearcore_options opt;
        gearcore_options_init(&opt);
        opt.t_end = 0.05;
        opt.dt = 1e-4;
        gearcore_solution* sol = nullptr;
        REQUIRE(gearcore_simulate(cm, &opt, &sol) == GEARCORE_OK);
        gearcore::SimulationOptions o;
        o.t_end = 0.05;
        o.dt = 1e-4;
        const gearcore::Solution ref = gearcore::simulate(m, o);
        REQUIRE(ref.ok());
        const double *force = nullptr, *speed = nullptr;
        REQUIRE(gearcore_solution_force(sol, "mesh", &force) == GEARCORE_OK);
        REQUIRE(gearcore_solution_signal(sol, "gear", GEARCORE_VELOCITY, &speed) == GEARCORE_OK);
        long n = 0;
        REQUIRE(gearcore_solution_num_samples(sol, &n) == GEARCORE_OK);
        REQUIRE(n == ref.filled);
        const int e = m.element_index("mesh"), d = m.dof_index("gear");
        bool same = true;
        double peak = 0.0;
        for (long k = 0; k < n; ++k) {
            same = same && force[k] == ref.force[static_cast<size_t>(e * ref.capacity + k)] &&
                   speed[k] == ref.velocity[static_cast<size_t>(d * ref.capacity + k)];
            peak = std::max(peak, force[k]);
        }
        CHECK(same);
        CHECK(peak > 31.0 / 0.0465);  // the mesh carries the load (and its dynamic part)
        gearcore_stats stats;
        REQUIRE(gearcore_solution_stats(sol, &stats) == GEARCORE_OK);
        // Lumped: the stiffness jumps are located events; geometric: no jumps to locate.
        if (!geometric) CHECK(stats.reinitializations > 20);
        gearcore_solution_free(sol);
        gearcore_model_free(cm);
    }
}

TEST_CASE("C API: gear mesh arguments are checked") {
    MeshArrays arrays;
    gearcore_gear_mesh g;
    fill_mesh(g, arrays);
    gearcore::GearMeshSpec defaults;
    gearcore_gear_mesh fresh;
    REQUIRE(gearcore_gear_mesh_init(&fresh) == GEARCORE_OK);
    CHECK(fresh.jump_threshold == defaults.jump_threshold);
    CHECK(fresh.jump_width == defaults.jump_width);
    CHECK(fresh.law == GEARCORE_LAW_ELASTOBACKLASH);
    CHECK(fresh.knots == nullptr);
    CHECK(gearcore_gear_mesh_init(nullptr) == GEARCORE_ERROR_NULL_POINTER);

    gearcore_model* m = nullptr;
    REQUIRE(gearcore_model_create(&m) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_inertia(m, "p", 2e-3, nullptr) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_inertia(m, "g", 5e-3, nullptr) == GEARCORE_OK);
    auto add = [&](const gearcore_gear_mesh& spec, const char* lateral = nullptr) {
        return gearcore_model_add_gear_mesh(m, "mesh", "p", "g", lateral, nullptr, &spec);
    };
    CHECK(gearcore_model_add_gear_mesh(m, "mesh", "p", "g", nullptr, nullptr, nullptr) ==
          GEARCORE_ERROR_NULL_POINTER);
    gearcore_gear_mesh bad = g;
    bad.knots = nullptr;
    CHECK(add(bad) == GEARCORE_ERROR_NULL_POINTER);
    CHECK(contains(gearcore_last_error(), "mesh.knots is NULL"));
    bad = g;
    bad.n_segments = 0;
    CHECK(add(bad) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "n_segments"));
    bad = g;
    bad.law = 5;
    CHECK(add(bad) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "law"));
    bad = g;
    bad.pinion_errors = nullptr;
    CHECK(add(bad) == GEARCORE_ERROR_NULL_POINTER);
    bad = g;
    bad.n_pinion_errors = 19;  // one per tooth
    CHECK(add(bad) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "pinion_errors"));
    bad = g;
    gearcore_tooth_defect wide{0, 3, 0.5, 0.0, 0.0, 0.0, 0.0};
    bad.defects = &wide;
    CHECK(add(bad) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "width"));
    CHECK(add(g, "nope") == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "nope"));
    CHECK(add(g) == GEARCORE_OK);
    CHECK(add(g) == GEARCORE_ERROR_INVALID_ARGUMENT);  // the name is taken
    gearcore_model_free(m);
}

namespace {

// A 19-tooth gear (module 8 mm, 20 deg) prescribed to roll along a fixed rack, its centre
// a free carrier pushed along the rack, which has two pitch deviations, a centre-distance
// step and a drift where the carrier passes in 20 ms: through the C API.
struct RackArrays {
    double knots[2] = {0.0, 1.6 * 2.0 * M_PI / 19.0};
    double stiffness[4] = {4e8, 0.0, 0.0, 0.0};
    gearcore_rack_pitch_deviation deviations[2] = {{1, 2e-6}, {-1, -1e-6}};
    double steps[2] = {0.004, 1e-6};           // (position, step)
    double drifts[3] = {0.002, 0.008, -2e-6};  // (start, end, change)
    gearcore_mesh_term extra{"slider", 0.1};
};

constexpr double kRackV = 0.5;  // m/s along the rack
const double kRackAlpha = 20.0 * M_PI / 180.0;
const double kRackR = 19 * 8e-3 / 2.0;

void fill_rack(gearcore_rack_mesh& g, const RackArrays& a) {
    REQUIRE(gearcore_rack_mesh_init(&g) == GEARCORE_OK);
    g.pitch_radius = kRackR;
    g.base_radius = kRackR * std::cos(kRackAlpha);
    g.teeth = 19;
    g.pressure_angle = kRackAlpha;
    g.rack_pitch = M_PI * 8e-3;
    g.pitch_point_phase = 0.2;
    g.face_width = 0.03;
    g.n_segments = 1;
    g.knots = a.knots;
    g.stiffness = a.stiffness;
    g.backlash = 1e-4;
    g.damping = 2e3;
    g.phase_offset = 0.2;  // the gear centre at xi = 0 on the rack at t = 0
    g.n_pitch_deviations = 2;
    g.pitch_deviations = a.deviations;
    g.n_centre_steps = 1;
    g.centre_steps = a.steps;
    g.n_centre_drifts = 1;
    g.centre_drifts = a.drifts;
    g.carrier = "carrier";
    g.n_extra_terms = 1;
    g.extra_terms = &a.extra;
}

gearcore_model* rack_model_c() {
    gearcore_model* m = nullptr;
    REQUIRE(gearcore_model_create(&m) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_inertia(m, "gear", 0.01, nullptr) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_mass(m, "carrier", 20.0, nullptr) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_mass(m, "slider", 1.0, nullptr) == GEARCORE_OK);
    REQUIRE(gearcore_model_prescribe(m, "gear", 0.0, -kRackV / kRackR, 0, nullptr) == GEARCORE_OK);
    REQUIRE(gearcore_model_set_speed(m, "carrier", kRackV, 0.0, 0.0) == GEARCORE_OK);
    REQUIRE(gearcore_model_add_spring(m, "slider_spring", "slider", nullptr, 1e6, 50.0, 1.0, 1.0) ==
            GEARCORE_OK);
    REQUIRE(gearcore_model_add_load(m, "push", "carrier", 2000.0, 0, nullptr) == GEARCORE_OK);
    return m;
}

}  // namespace

TEST_CASE("C API: a rack mesh equals the C++ core's, bit for bit") {
    CHECK(gearcore_api_version() == 4);
    RackArrays arrays;
    gearcore_rack_mesh g;
    fill_rack(g, arrays);
    gearcore_model* cm = rack_model_c();
    REQUIRE(gearcore_model_add_rack_mesh(cm, "mesh", "gear", &g) == GEARCORE_OK);

    gearcore::Model m;  // the same model through the C++ API
    m.add_inertia("gear", 0.01);
    m.add_mass("carrier", 20.0);
    m.add_mass("slider", 1.0);
    m.prescribe("gear", 0.0, -kRackV / kRackR, {});
    m.set_speed("carrier", kRackV);
    m.add_spring("slider_spring", "slider", "", 1e6, 50.0);
    m.add_load("push", "carrier", 2000.0, {});
    gearcore::RackMeshSpec s;
    s.pitch_radius = kRackR;
    s.base_radius = kRackR * std::cos(kRackAlpha);
    s.teeth = 19;
    s.pressure_angle = kRackAlpha;
    s.rack_pitch = M_PI * 8e-3;
    s.pitch_point_phase = 0.2;
    s.face_width = 0.03;
    s.profile.knots = {arrays.knots[0], arrays.knots[1]};
    s.profile.stiffness = {{4e8, 0.0, 0.0, 0.0}};
    s.profile.error = {{0.0, 0.0, 0.0, 0.0}};
    s.backlash = 1e-4;
    s.damping = 2e3;
    s.phase_offset = 0.2;
    s.pitch_deviations = {{1, 2e-6}, {-1, -1e-6}};
    s.centre_steps = {{0.004, 1e-6}};
    s.centre_drifts = {{0.002, 0.008, -2e-6}};
    s.carrier = "carrier";
    s.extra_terms = {{"slider", 0.1}};
    m.add_rack_mesh("mesh", "gear", s);

    gearcore_options opt;
    gearcore_options_init(&opt);
    opt.t_end = 0.02;
    opt.dt = 1e-4;
    gearcore_solution* sol = nullptr;
    REQUIRE(gearcore_simulate(cm, &opt, &sol) == GEARCORE_OK);
    gearcore::SimulationOptions o;
    o.t_end = 0.02;
    o.dt = 1e-4;
    const gearcore::Solution ref = gearcore::simulate(m, o);
    REQUIRE(ref.ok());
    const double* force = nullptr;
    REQUIRE(gearcore_solution_force(sol, "mesh", &force) == GEARCORE_OK);
    long n = 0;
    REQUIRE(gearcore_solution_num_samples(sol, &n) == GEARCORE_OK);
    REQUIRE(n == ref.filled);
    const int e = m.element_index("mesh");
    bool same = true;
    double peak = 0.0;
    for (long k = 0; k < n; ++k) {
        same = same && force[k] == ref.force[static_cast<size_t>(e * ref.capacity + k)];
        peak = std::max(peak, force[k]);
    }
    CHECK(same);
    CHECK(peak > 2000.0 / std::cos(kRackAlpha));  // the mesh pushes the carrier along
    long events = 0;
    REQUIRE(gearcore_solution_num_events(sol, &events) == GEARCORE_OK);
    CHECK(events >= 1);  // the centre-distance step at least
    gearcore_solution_free(sol);
    gearcore_model_free(cm);
}

TEST_CASE("C API: rack mesh arguments are checked") {
    RackArrays arrays;
    gearcore_rack_mesh g;
    fill_rack(g, arrays);
    gearcore::RackMeshSpec defaults;
    gearcore_rack_mesh fresh;
    REQUIRE(gearcore_rack_mesh_init(&fresh) == GEARCORE_OK);
    CHECK(fresh.jump_threshold == defaults.jump_threshold);
    CHECK(fresh.jump_width == defaults.jump_width);
    CHECK(fresh.max_teeth == defaults.max_teeth);
    CHECK(fresh.geometric == 0);
    CHECK(fresh.law == GEARCORE_LAW_ELASTOBACKLASH);
    CHECK(fresh.knots == nullptr);
    CHECK(fresh.rack == nullptr);
    CHECK(fresh.n_pitch_deviations == 0);
    CHECK(gearcore_rack_mesh_init(nullptr) == GEARCORE_ERROR_NULL_POINTER);

    gearcore_model* m = rack_model_c();
    auto add = [&](const gearcore_rack_mesh& spec) {
        return gearcore_model_add_rack_mesh(m, "mesh", "gear", &spec);
    };
    CHECK(gearcore_model_add_rack_mesh(m, "mesh", "gear", nullptr) == GEARCORE_ERROR_NULL_POINTER);
    CHECK(gearcore_model_add_rack_mesh(m, "mesh", nullptr, &g) == GEARCORE_ERROR_NULL_POINTER);
    CHECK(contains(gearcore_last_error(), "gear is NULL"));
    CHECK(gearcore_model_add_rack_mesh(nullptr, "mesh", "gear", &g) == GEARCORE_ERROR_NULL_POINTER);
    gearcore_rack_mesh bad = g;
    bad.knots = nullptr;
    CHECK(add(bad) == GEARCORE_ERROR_NULL_POINTER);
    CHECK(contains(gearcore_last_error(), "mesh.knots is NULL"));
    bad = g;
    bad.law = 5;
    CHECK(add(bad) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "law"));
    bad = g;
    bad.pitch_deviations = nullptr;
    CHECK(add(bad) == GEARCORE_ERROR_NULL_POINTER);
    CHECK(contains(gearcore_last_error(), "mesh.pitch_deviations is NULL"));
    bad = g;
    bad.n_centre_steps = -1;
    CHECK(add(bad) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "mesh.n_centre_steps must be >= 0"));
    bad = g;
    bad.centre_drifts = nullptr;
    CHECK(add(bad) == GEARCORE_ERROR_NULL_POINTER);
    bad = g;
    const gearcore_mesh_term nameless{nullptr, 1.0};
    bad.extra_terms = &nameless;
    CHECK(add(bad) == GEARCORE_ERROR_NULL_POINTER);
    CHECK(contains(gearcore_last_error(), "mesh.extra_terms[0].dof is NULL"));
    bad = g;
    const double backwards[3] = {0.008, 0.002, 1e-6};
    bad.centre_drifts = backwards;
    CHECK(add(bad) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(),
                   "rack mesh 'mesh': centre_drifts[0]: the end 0.002 m must lie beyond"));
    bad = g;
    bad.rack_pitch = 0.02;
    CHECK(add(bad) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "rack_pitch 0.02 m must be the gear's pitch"));
    bad = g;
    bad.max_teeth = 2;
    CHECK(add(bad) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "above the limit max_teeth = 2"));
    bad = g;
    bad.normal = "nope";
    CHECK(add(bad) == GEARCORE_ERROR_INVALID_ARGUMENT);
    CHECK(contains(gearcore_last_error(), "nope"));
    bad = g;
    bad.carrier = "";  // "" is none, as NULL
    bad.n_extra_terms = 0;
    CHECK(gearcore_model_add_rack_mesh(m, "fixed", "gear", &bad) == GEARCORE_OK);
    CHECK(add(g) == GEARCORE_OK);
    CHECK(add(g) == GEARCORE_ERROR_INVALID_ARGUMENT);  // the name is taken
    gearcore_model_free(m);
}
