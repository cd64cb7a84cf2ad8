// Batch runs: reducers against closed forms, results independent of the thread count,
// failures reported per variant, cancellation, kept solutions with back-pressure.
#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "gearcore/batch.hpp"

using namespace gearcore;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A mass flying between two walls (a clearance to ground), starting centred at v0.
Model walls(double v0, double backlash, double k = 1e6, double mass = 1.0) {
    Model m;
    m.add_mass("x", mass);
    m.add_clearance("gap", "x", "", k, backlash, 0.0, 1.0, 1.0,
                    gearcore::ContactLaw::elastobacklash);
    m.set_initial("x", std::nullopt, v0);
    return m;
}

// A free mass on a spring to a prescribed base moving A cos(w t): the base's acceleration
// RMS over whole periods is A w^2 / sqrt(2).
Model shaker(double amplitude, double omega, double k) {
    Model m;
    m.add_inertia("base", 1.0);
    m.prescribe("base", 0.0, 0.0, {{omega, amplitude, 0.0}});
    m.add_inertia("mass", 0.5);
    m.add_spring("s", "base", "mass", k, 0.1);
    return m;
}

Reducer make(ReducerKind kind, const std::string& target, double t_from = 0.0, double t_to = 0.0,
             double threshold = 0.0, double scale = 1.0) {
    Reducer r;
    r.kind = kind;
    r.target = target;
    r.whole_run = !(t_to > t_from);
    r.t_from = t_from;
    r.t_to = t_to;
    r.threshold = threshold;
    r.scale = scale;
    return r;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_CASE("exact RMS reducer: a prescribed harmonic's acceleration over whole periods") {
    const double amplitude = 1e-3, omega = 2 * kPi * 50.0;
    SimulationOptions opt;
    opt.t_end = 0.2;
    opt.dt = 1e-3;  // 20 samples a period: the sampled RMS differs, the quadrature does not
    const std::vector<Reducer> reducers = {
        make(ReducerKind::rms, "base", 0.02, 0.12),
        make(ReducerKind::scaled_rms, "base", 0.02, 0.12, 0.0, 2.5),
        make(ReducerKind::peak, "base"),
        // Samples 0..99: five whole periods of 20 samples.
        make(ReducerKind::crest_factor, "base", 0.0, 0.099),
        make(ReducerKind::kurtosis, "base", 0.0, 0.099)};
    const auto results = run_batch({shaker(amplitude, omega, 100.0)}, opt, reducers);
    REQUIRE(results.size() == 1);
    const VariantResult& r = results[0];
    REQUIRE(r.done);
    REQUIRE(r.status == 0);
    const double rms = amplitude * omega * omega / std::sqrt(2.0);
    CHECK(r.values[0] == doctest::Approx(rms).epsilon(1e-8));
    CHECK(r.values[1] == doctest::Approx(2.5 * r.values[0]).epsilon(1e-15));
    CHECK(r.values[2] == doctest::Approx(amplitude * omega * omega).epsilon(1e-12));  // t = 0
    CHECK(r.values[3] == doctest::Approx(std::sqrt(2.0)).epsilon(1e-12));
    CHECK(r.values[4] == doctest::Approx(1.5).epsilon(1e-12));  // sine: 3/2
    CHECK(r.stats.steps > 0);
}

TEST_CASE("impact and free-flight reducers: a mass between two walls") {
    const double v0 = 0.5, b = 2e-3, k = 1e6;
    const double flight = b / v0, contact = kPi / std::sqrt(k);  // mass 1 kg
    SimulationOptions opt;
    opt.t_end = 0.1;
    opt.dt = 1e-4;
    opt.rtol = 1e-10;
    // Closed form over a window [t0, t1]: onsets at b/(2 v0) + i (flight + contact).
    auto expected = [&](double t0, double t1, long& impacts, double& free) {
        impacts = 0;
        free = 0.0;
        double start = 0.0;  // current free flight [start, end)
        double end = 0.5 * flight;
        while (start < t1) {
            free += std::max(0.0, std::min(end, t1) - std::max(start, t0));
            if (end >= t0 && end <= t1) ++impacts;
            start = end + contact;
            end = start + flight;
        }
    };
    const std::vector<Reducer> reducers = {
        make(ReducerKind::impacts, "gap"),
        make(ReducerKind::impact_rate, "gap"),
        make(ReducerKind::free_flight_fraction, "gap"),
        make(ReducerKind::impacts, "gap", 0.03, 0.07),
        make(ReducerKind::free_flight_fraction, "gap", 0.03, 0.07),
        make(ReducerKind::impacts, "gap", 0.0, 0.0, 0.6),  // slower than the threshold
    };
    const auto results = run_batch({walls(v0, b, k)}, opt, reducers);
    const VariantResult& r = results[0];
    REQUIRE(r.status == 0);
    long n_all = 0, n_win = 0;
    double free_all = 0.0, free_win = 0.0;
    expected(0.0, 0.1, n_all, free_all);
    expected(0.03, 0.07, n_win, free_win);
    CHECK(n_all == 14);
    CHECK(r.values[0] == static_cast<double>(n_all));
    CHECK(r.values[1] == doctest::Approx(static_cast<double>(n_all) / 0.1).epsilon(1e-12));
    CHECK(r.values[2] == doctest::Approx(free_all / 0.1).epsilon(1e-6));
    CHECK(r.values[3] == static_cast<double>(n_win));
    CHECK(r.values[4] == doctest::Approx(free_win / 0.04).epsilon(1e-6));
    CHECK(r.values[5] == 0.0);
}

TEST_CASE("batch results do not depend on the thread count, bit for bit") {
    std::vector<Model> variants;
    for (int i = 0; i < 6; ++i) variants.push_back(walls(0.3 + 0.1 * i, 2e-3));
    SimulationOptions opt;
    opt.t_end = 0.05;
    opt.dt = 1e-4;
    const std::vector<Reducer> reducers = {make(ReducerKind::rms, "x", 0.01, 0.05),
                                           make(ReducerKind::kurtosis, "x"),
                                           make(ReducerKind::free_flight_fraction, "gap")};
    const auto one = run_batch(variants, opt, reducers, 1);
    const auto two = run_batch(variants, opt, reducers, 2);
    const auto four = run_batch(variants, opt, reducers, 4, true);
    for (std::size_t i = 0; i < variants.size(); ++i) {
        // Also equal to the one-by-one run.
        const Solution sol = simulate(variants[i], opt);
        CHECK(one[i].stats.steps == sol.stats.steps);
        for (std::size_t j = 0; j < reducers.size(); ++j) {
            CHECK(same_bits(one[i].values[j], reduce(sol, reducers[j])));
            CHECK(same_bits(one[i].values[j], two[i].values[j]));
            CHECK(same_bits(one[i].values[j], four[i].values[j]));
        }
        CHECK(one[i].stats.rhs_evals == two[i].stats.rhs_evals);
        REQUIRE(four[i].solution);
        CHECK(four[i].solution->acceleration == sol.acceleration);
    }
}

TEST_CASE("a failing variant is reported, the others run") {
    std::vector<Model> variants = {walls(0.5, 2e-3), walls(0.5, 2e-3), walls(0.5, 2e-3)};
    std::vector<SimulationOptions> options(3);
    for (auto& o : options) {
        o.t_end = 0.02;
        o.dt = 1e-4;
    }
    options[1].max_steps = 10;  // too much work
    options[2].atol = {1e-9};   // wrong size: simulate throws
    Batch batch(variants, options, {{make(ReducerKind::impacts, "gap")}}, BatchOptions{});
    batch.start();
    batch.join();
    CHECK(batch.result(0).status == 0);
    CHECK(batch.result(0).values[0] > 0);
    CHECK(batch.result(1).done);
    CHECK(batch.result(1).status == kTooManySteps);
    CHECK(batch.result(1).flag_name == "CV_TOO_MUCH_WORK");
    CHECK(std::isnan(batch.result(1).values[0]));
    CHECK(batch.result(2).status == kVariantError);
    CHECK(batch.result(2).flag_name == "INVALID");
    CHECK(batch.result(2).message.find("atol") != std::string::npos);

    // An unknown reducer target fails that variant with a message naming it.
    const auto bad = run_batch({walls(0.5, 2e-3)}, options[0], {make(ReducerKind::rms, "nope")});
    CHECK(bad[0].status == kVariantError);
    CHECK(bad[0].message.find("nope") != std::string::npos);
    // A window outside the run.
    const auto outside =
        run_batch({walls(0.5, 2e-3)}, options[0], {make(ReducerKind::rms, "x", 0.01, 0.5)});
    CHECK(outside[0].status == kVariantError);
    CHECK(outside[0].message.find("window") != std::string::npos);
}

TEST_CASE("batch arguments are checked") {
    SimulationOptions opt;
    CHECK_THROWS_AS(Batch({walls(0.5, 2e-3)}, {opt, opt}, {}, BatchOptions{}),
                    std::invalid_argument);
    CHECK_THROWS_AS(
        Batch({walls(0.5, 2e-3)}, {opt}, {{make(ReducerKind::rms, "x")}, {}}, BatchOptions{}),
        std::invalid_argument);
    CHECK_THROWS_AS(
        run_batch({walls(0.5, 2e-3)}, opt, {make(ReducerKind::impacts, "gap", 0, 0, -1)}),
        std::invalid_argument);
    CHECK(run_batch({}, opt, {}).empty());
}

TEST_CASE("cancel stops a batch promptly, running variants included") {
    std::vector<Model> variants(8, walls(0.5, 2e-3));
    SimulationOptions opt;
    opt.t_end = 50.0;  // seconds of work each
    opt.dt = 1e-3;
    BatchOptions bo;
    bo.threads = 2;
    Batch batch(variants, {opt}, {}, bo);
    const auto start = std::chrono::steady_clock::now();
    batch.start();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    batch.cancel();
    batch.join();
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    CHECK(elapsed < 2.0);
    for (std::size_t i = 0; i < variants.size(); ++i) CHECK_FALSE(batch.result(i).done);
    CHECK(batch.next_finished(0.0) == Batch::kAllReported);
}

TEST_CASE("kept solutions are handed over in completion order with back-pressure") {
    std::vector<Model> variants;
    for (int i = 0; i < 7; ++i) variants.push_back(walls(0.2 + 0.05 * i, 2e-3));
    SimulationOptions opt;
    opt.t_end = 0.01;
    opt.dt = 1e-4;
    BatchOptions bo;
    bo.threads = 2;
    bo.keep = {1};
    bo.max_pending_solutions = 1;
    Batch batch(variants, {opt}, {{make(ReducerKind::rms, "x")}}, bo);
    batch.start();
    std::vector<int> seen(variants.size(), 0);
    for (;;) {
        const long i = batch.next_finished(1.0);
        if (i == Batch::kAllReported) break;
        if (i == Batch::kTimeout) FAIL("no variant finished within 1 s");
        auto sol = batch.take_solution(i);
        REQUIRE(sol);
        CHECK(sol->ok());
        ++seen[static_cast<std::size_t>(i)];
    }
    batch.join();
    for (int s : seen) CHECK(s == 1);
}

TEST_CASE("a consumer's back-pressure: two kept solutions per worker the batch runs, plus two") {
    CHECK(gearcore::pending_solutions_for_consumer(1, 10) == 4);
    CHECK(gearcore::pending_solutions_for_consumer(3, 10) == 8);
    CHECK(gearcore::pending_solutions_for_consumer(4, 2) == 6);  // never more workers than variants
    CHECK(gearcore::pending_solutions_for_consumer(2, 0) == 4);  // at least one worker
}
