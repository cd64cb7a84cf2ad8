// The gear mesh element: profiles, jump interpolation, phase events, pair flanks,
// derivatives against finite differences, defects, and a simulation against the law.
#include <doctest/doctest.h>

#include <climits>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "gearcore/elements/gear_mesh.hpp"
#include "gearcore/simulate.hpp"
#include "jacobian_check.hpp"
#include "network.hpp"

using namespace gearcore;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A constant pair stiffness over eps mesh periods: the rectangular wave.
PairProfile rectangular(double k_pair, double eps, int z_pinion) {
    const double p = 2.0 * kPi / z_pinion;
    return PairProfile{{0.0, eps * p}, {{k_pair, 0.0, 0.0, 0.0}}, {{0.0, 0.0, 0.0, 0.0}}};
}

GearMeshSpec spec_for(const PairProfile& profile, int zp = 20, int zg = 31) {
    GearMeshSpec s;
    s.base_radius_pinion = 0.03;
    s.base_radius_gear = 0.0465;
    s.teeth_pinion = zp;
    s.teeth_gear = zg;
    s.profile = profile;
    s.backlash = 1e-4;
    s.damping = 500.0;
    s.face_width = 0.02;
    return s;
}

LawInput at(double delta, double rate, double phase, double phase_rate, int mode) {
    LawInput in;
    in.delta = delta;
    in.rate = rate;
    in.phase = phase;
    in.phase_rate = phase_rate;
    in.mode = mode;
    return in;
}

// The mode with the phase interval of phi and the given flank per slot.
int mode_with(const GearMesh& g, double phi, const std::vector<int>& flanks) {
    std::vector<int> none(g.num_surfaces(), 0);
    const int base = g.mode_for(at(0.0, 0.0, phi, 1.0, 0), none.data());  // all free
    int weight = g.num_phase() > 0 ? 2 * g.num_phase() : 1, out = base;
    for (int f : flanks) {
        out += weight * (f == 0 ? 0 : (f > 0 ? 1 : 2));
        weight *= 3;
    }
    return out;
}

void check_partials(const GearMesh& g, const LawInput& in) {
    const LawOutput out = g.evaluate(in);
    REQUIRE(std::isfinite(out.force));
    auto fd = [&](double LawInput::* field, double h) {
        LawInput p = in, m = in;
        p.*field += h;
        m.*field -= h;
        return (g.evaluate(p).force - g.evaluate(m).force) / (2.0 * h);
    };
    const double sd = std::abs(out.d_delta) * 1e-8 + 1.0;
    CHECK(out.d_delta == doctest::Approx(fd(&LawInput::delta, 1e-10)).epsilon(1e-6).scale(sd));
    CHECK(out.d_rate == doctest::Approx(fd(&LawInput::rate, 1e-6)).epsilon(1e-6).scale(1.0));
    CHECK(out.d_phase == doctest::Approx(fd(&LawInput::phase, 1e-7))
                             .epsilon(1e-5)
                             .scale(std::abs(out.d_phase) + 1.0));
    CHECK(out.d_phase_rate ==
          doctest::Approx(fd(&LawInput::phase_rate, 1e-3)).epsilon(1e-6).scale(1.0));
}

}  // namespace

TEST_CASE("rectangular wave: two events per mesh period, mean and levels") {
    const double k = 2e8, eps = 1.6;
    GearMesh g("mesh", 0, 1, spec_for(rectangular(k, eps, 20)));
    const double p = g.period();
    CHECK(p == doctest::Approx(2.0 * kPi / 20));
    CHECK(g.num_phase() == 2);
    CHECK(g.phase_points()[0] == doctest::Approx(0.0));
    CHECK(g.phase_points()[1] == doctest::Approx(0.6 * p));
    CHECK(g.bridged_jumps() == 0);
    CHECK(g.slots() == 3);
    CHECK(g.mean_stiffness() == doctest::Approx(eps * k));
    CHECK(g.rest_stiffness() == doctest::Approx(eps * k));
    CHECK(g.num_surfaces() == 2 + 2 * 3);
    for (double phi : {0.1 * p, 0.59 * p, 5.3 * p, -2.7 * p, 1e4 * p + 0.2 * p})
        CHECK(g.mesh_stiffness(phi) == doctest::Approx(2 * k));
    for (double phi : {0.61 * p, 0.99 * p, -2.2 * p, 1e4 * p + 0.7 * p})
        CHECK(g.mesh_stiffness(phi) == doctest::Approx(k));
}

TEST_CASE("sliced helical staircase: small steps are bridged, the mean is kept") {
    // 20 slices of a spur pair (eps_alpha 1.5) shifted over eps_beta = 1: each step is
    // k_pair/20, 1/50 of the mean mesh stiffness: below the 5 % threshold.
    const int zp = 23, slices = 20;
    const double p = 2.0 * kPi / zp, ea = 1.5, eb = 1.0, kp = 3e8;
    std::vector<double> edges;
    for (int j = 0; j < slices; ++j) {
        edges.push_back(j * eb * p / slices);
        edges.push_back(j * eb * p / slices + ea * p);
    }
    std::sort(edges.begin(), edges.end());
    PairProfile prof;
    prof.knots.push_back(0.0);
    for (size_t i = 1; i < edges.size(); ++i) {
        if (edges[i] - prof.knots.back() < 1e-12) continue;
        const double mid = 0.5 * (prof.knots.back() + edges[i]);
        int active = 0;
        for (int j = 0; j < slices; ++j) {
            const double s0 = j * eb * p / slices;
            active += (mid >= s0 && mid < s0 + ea * p) ? 1 : 0;
        }
        prof.stiffness.push_back({kp * active / slices, 0.0, 0.0, 0.0});
        prof.error.push_back({0.0, 0.0, 0.0, 0.0});
        prof.knots.push_back(edges[i]);
    }
    GearMesh g("helical", 0, 1, spec_for(prof, zp, 41));
    CHECK(g.num_phase() == 0);
    CHECK(g.bridged_jumps() == 2 * slices);
    const double mean = kp * ea;  // every slice carries kp/slices over ea periods
    CHECK(g.mean_stiffness() == doctest::Approx(mean).epsilon(1e-12));
    // The mesh stiffness over one period: continuous, and its mean is kept by the bridges.
    double sum = 0.0, worst_step = 0.0, last = g.mesh_stiffness(0.0);
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
        const double v = g.mesh_stiffness((i + 0.5) * p / n);
        sum += v;
        worst_step = std::max(worst_step, std::abs(v - last));
        last = v;
    }
    CHECK(sum / n == doctest::Approx(mean).epsilon(1e-6));
    CHECK(worst_step < 0.01 * mean);
    // A threshold of zero events every step instead.
    GearMeshSpec s = spec_for(prof, zp, 41);
    s.jump_threshold = 0.0;
    GearMesh evented("helical", 0, 1, s);
    CHECK(evented.num_phase() > 0);
    CHECK(evented.bridged_jumps() == 0);
}

TEST_CASE("gear mesh law: derivatives against finite differences in every mode") {
    const int zp = 20;
    const double p = 2.0 * kPi / zp;
    // A pair stiffness that rises and falls (cubic pieces) with a smooth profile error.
    PairProfile prof;
    prof.knots = {0.0, 0.5 * p, 1.1 * p, 1.7 * p};
    prof.stiffness = {
        {1e8, 2e8 / p, 0.0, 0.0}, {2e8, 1e7 / p, -3e7 / (p * p), 0.0}, {1.5e8, -1e8 / p, 0.0, 0.0}};
    const double e0 = 2e-6;
    prof.error = {{e0, -4e-6 / p, 0.0, 0.0},
                  {0.0, 0.0, 1e-6 / (p * p), 0.0},
                  {0.36e-6, 2e-6 / p, -1e-6 / (p * p), 5e-7 / (p * p * p)}};
    // Make the error continuous: evaluate the ends and re-anchor.
    auto val = [](const std::array<double, 4>& c, double u) {
        return c[0] + u * (c[1] + u * (c[2] + u * c[3]));
    };
    prof.error[1][0] = val(prof.error[0], 0.5 * p);
    prof.error[2][0] = val(prof.error[1], 0.6 * p);
    for (bool eid : {false, true})
        for (ContactLaw law : {ContactLaw::elastobacklash, ContactLaw::kelvin_voigt}) {
            GearMeshSpec s = spec_for(prof, zp, 31);
            s.error_in_damping = eid;
            s.law = law;
            s.pinion_errors.assign(zp, 0.0);
            s.pinion_errors[2] = 3e-6;
            s.defects = {ToothDefect{false, 1, 0.004, 0.0, 0.0},
                         ToothDefect{true, 2, 0.002, 0.0, 1e-6}};
            GearMesh g("mesh", 0, 1, s);
            REQUIRE(g.num_phase() > 0);
            const double b2 = 0.5e-4;
            for (double phi : {1.23 * p, 2.37 * p, 2.81 * p, -0.4 * p})
                for (int f0 : {-1, 0, 1})
                    for (int f1 : {-1, 1}) {
                        std::vector<int> flanks(g.slots(), f0);
                        flanks[1] = f1;
                        const int mode = mode_with(g, phi, flanks);
                        for (double delta : {b2 + 7e-6, -b2 - 5e-6})
                            for (double rate : {-0.003, 0.002})
                                check_partials(g, at(delta, rate, phi, 93.0, mode));
                    }
        }
}

TEST_CASE("mode logic: flanks from the surfaces, phase intervals from the crossings") {
    const double k = 2e8;
    GearMeshSpec s = spec_for(rectangular(k, 1.6, 20));
    s.pinion_errors.assign(20, 0.0);
    s.pinion_errors[3] = 20e-6;  // tooth 3 is thin: its pair separates under light load
    GearMesh g("mesh", 0, 1, s);
    const double p = g.period(), b2 = 0.5e-4;
    std::vector<int> none(g.num_surfaces(), 0);
    // At phi = 3.3 p pairs 2 and 3 share the load; a deflection of 5 um beyond the
    // backlash closes pair 2 only.
    const double phi = 3.3 * p;
    const int mode = g.mode_for(at(b2 + 5e-6, 0.0, phi, 10.0, 0), none.data());
    const std::vector<int> flanks = g.flank_states(mode);
    for (int slot = 0; slot < g.slots(); ++slot) {
        const long n = g.slot_pair(slot, phi);
        if (n == 3) CHECK(flanks[slot] == 0);
        if (n == 2) CHECK(flanks[slot] == 1);
    }
    const LawOutput out = g.evaluate(at(b2 + 5e-6, 0.0, phi, 10.0, mode));
    CHECK(out.force == doctest::Approx(k * 5e-6));  // one pair, no damping force at rest
    CHECK(g.reported_mode(at(b2 + 5e-6, 0.0, phi, 10.0, mode)) == 1);
    // Coast flank.
    const int coast = g.mode_for(at(-b2 - 5e-6, 0.0, phi, 10.0, 0), none.data());
    CHECK(g.reported_mode(at(-b2 - 5e-6, 0.0, phi, 10.0, coast)) == -1);
    CHECK(g.evaluate(at(-b2 - 5e-6, 0.0, phi, 10.0, coast)).force < 0.0);
    // Free.
    const int free_mode = g.mode_for(at(0.0, 0.0, phi, 10.0, 0), none.data());
    CHECK(g.reported_mode(at(0.0, 0.0, phi, 10.0, free_mode)) == 0);
    CHECK(g.evaluate(at(0.0, 0.0, phi, 10.0, free_mode)).force == 0.0);

    // A root of the entry surface at phi = 4p: forward into the double-contact interval,
    // backward into the single-contact one before it.
    std::vector<int> crossing(g.num_surfaces(), 0);
    const double entry = 6.0 * p;
    std::vector<double> gv(g.num_surfaces());
    g.surfaces(at(b2 + 5e-6, 0.0, entry + 1e-9, 1.0, mode), gv.data());
    crossing[0] = gv[0] > 0 ? 1 : -1;  // moving forward, the sign it took
    const int fwd = g.mode_for(at(b2 + 5e-6, 0.0, entry, 1.0, mode), crossing.data());
    crossing[0] = -crossing[0];
    const int back = g.mode_for(at(b2 + 5e-6, 0.0, entry, -1.0, mode), crossing.data());
    CHECK(g.evaluate(at(b2 + 5e-6, 0.0, entry + 1e-3 * p, 1.0, fwd)).force ==
          doctest::Approx(2 * k * 5e-6));
    CHECK(g.evaluate(at(b2 + 5e-6, 0.0, entry - 1e-3 * p, 1.0, back)).force ==
          doctest::Approx(k * 5e-6));
    // Within the mode the law continues across the event: the double-contact law just
    // before the entry (an overshoot backwards), the single-contact law just after.
    CHECK(g.evaluate(at(b2 + 5e-6, 0.0, entry - 1e-3 * p, 1.0, fwd)).force ==
          doctest::Approx(2 * k * 5e-6));
    CHECK(g.evaluate(at(b2 + 5e-6, 0.0, entry + 1e-3 * p, 1.0, back)).force ==
          doctest::Approx(k * 5e-6));
    // Beyond a quarter period the mode no longer reaches: a non-finite force.
    CHECK(std::isnan(g.evaluate(at(b2 + 5e-6, 0.0, entry + 0.9 * p, 1.0, back)).force));
}

TEST_CASE("gear mesh validation names the argument and its value") {
    auto message = [](GearMeshSpec s) {
        try {
            GearMesh g("m", 0, 1, std::move(s));
        } catch (const std::invalid_argument& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    const PairProfile rect = rectangular(2e8, 1.6, 20);
    GearMeshSpec s = spec_for(rect);
    s.base_radius_gear = -1.0;
    CHECK(message(s).find("base_radius_gear") != std::string::npos);
    s = spec_for(rectangular(2e8, 0.9, 20));
    CHECK(message(s).find("contact ratio") != std::string::npos);
    s = spec_for(rect);
    s.defects = {ToothDefect{false, 20, 0.002, 0.0, 0.0}};
    CHECK(message(s).find("tooth must lie in [0, 19]") != std::string::npos);
    s.defects = {ToothDefect{true, 30, 0.002, 0.0, 0.0}};
    CHECK(message(s).empty());
    s.defects = {ToothDefect{true, 31, 0.002, 0.0, 0.0}};
    CHECK(message(s).find("gear teeth") != std::string::npos);
    s.defects = {ToothDefect{false, 3, 0.03, 0.0, 0.0}};
    CHECK(message(s).find("face width") != std::string::npos);
    s.defects = {ToothDefect{false, 3, 0.0195, 0.0, 0.0}};  // 2.5 % left
    CHECK(message(s).find("at least 5 %") != std::string::npos);
    s.defects = {ToothDefect{false, 3, 0.012, 0.0, 0.0}, ToothDefect{true, 3, 0.008, 0.0, 0.0}};
    CHECK(message(s).find("pinion tooth 3, gear tooth 3") != std::string::npos);
    s = spec_for(rect);
    s.profile.error[0][1] = 1.0;
    s.profile.knots = {0.0, 0.1, 2.0 * kPi / 20 * 1.6};
    s.profile.stiffness.push_back({2e8, 0, 0, 0});
    s.profile.error.push_back({0.0, 0, 0, 0});
    CHECK(message(s).find("continuous") != std::string::npos);
    s = spec_for(rect);
    s.jump_width = 0.9;
    CHECK(message(s).find("jump_width") != std::string::npos);
    s = spec_for(rect);
    s.pinion_errors = {1.0, 2.0};
    CHECK(message(s).find("pinion_errors must have one value per tooth (20)") != std::string::npos);
}

TEST_CASE("defect: the damaged pair's stiffness scaled by 1 - f/b") {
    GearMeshSpec s = spec_for(rectangular(2e8, 1.6, 20));
    s.defects = {ToothDefect{false, 5, 0.005, 0.0, 0.0}};  // a quarter of the 20 mm face
    GearMesh g("m", 0, 1, s);
    CHECK(g.pair_scale(5) == doctest::Approx(0.75));
    CHECK(g.pair_scale(5 + 20) == doctest::Approx(0.75));
    CHECK(g.pair_scale(4) == 1.0);
    const double p = g.period();
    CHECK(g.mesh_stiffness(5.8 * p) == doctest::Approx(0.75 * 2e8));  // pair 5 alone
    CHECK(g.mesh_stiffness(5.3 * p) == doctest::Approx(1.75 * 2e8));  // with pair 4
}

TEST_CASE("defect: a pit's depth over its extent only, with C1 edges; its validation") {
    GearMeshSpec s = spec_for(rectangular(2e8, 1.6, 20));
    s.defects = {ToothDefect{false, 5, 0.005, 0.0, 10e-6, 0.25, 0.75}};
    GearMesh g("m", 0, 1, s);
    const double length = g.contact_length();
    auto error_of = [&](long n, double frac) {
        // The error through the flank surface g = delta - e - b/2 at delta = 0.
        LawInput in;
        in.phase = static_cast<double>(n) * g.period() + frac * length;
        std::vector<double> surf(g.num_surfaces());
        g.surfaces(in, surf.data());
        const int slot = static_cast<int>(((n % g.slots()) + g.slots()) % g.slots());
        return -surf[g.num_phase() + 2 * slot] - 0.5 * s.backlash;
    };
    CHECK(error_of(5, 0.5) == doctest::Approx(10e-6));       // inside: the full depth
    CHECK(error_of(5, 0.2) == 0.0);                          // before the pit
    CHECK(error_of(5, 0.8) == 0.0);                          // after it
    CHECK(error_of(6, 0.5) == 0.0);                          // another tooth
    CHECK(error_of(5 + 20, 0.5) == doctest::Approx(10e-6));  // the same tooth a turn later
    const double edge = error_of(5, 0.25 + 0.025);           // mid-ramp: half the depth
    CHECK(edge == doctest::Approx(5e-6));
    // The stiffness loss (a quarter of the face) over the extent only: pair 5 alone at
    // half its contact, with pair 4 before the pit.
    const double p = g.period();
    CHECK(g.mesh_stiffness(5 * p + 0.5 * length) == doctest::Approx(0.75 * 2e8));
    CHECK(g.mesh_stiffness(5 * p + 0.1 * length) == doctest::Approx(2.0 * 2e8));
    s.defects = {ToothDefect{false, 5, 0.005, 0.0, 10e-6, 0.6, 0.4}};
    CHECK_THROWS_WITH_AS(GearMesh("m", 0, 1, s), doctest::Contains("0 <= start < end <= 1"),
                         std::invalid_argument);
}

TEST_CASE("network: the phase column of the Jacobian against finite differences") {
    // Lumped, then geometric at a phase where pair 5 is 0.02 periods beyond the pinion's
    // tip (its tip corner on the gear's flank: the lever arm in the pinion's row) and
    // pair 6 on its flank.
    for (const bool geometric : {false, true}) {
        Model m;
        m.add_inertia("motor", 0.01);
        m.add_inertia("pinion", 2e-4);
        m.add_inertia("gear", 6e-4);
        m.add_mass("yp", 1.5);
        m.add_mass("yg", 2.5);
        const double w = 150.0;
        m.set_speed("motor", w);
        m.set_speed("pinion", w);
        m.set_speed("gear", w * 0.03 / 0.0465);
        m.add_spring("shaft", "motor", "pinion", 500.0, 0.1);
        m.add_spring("bp", "yp", "", 1e8, 100.0);
        m.add_spring("bg", "yg", "", 1e8, 100.0);
        const int zp = 20;
        const double p = 2.0 * kPi / zp;
        PairProfile prof;
        prof.knots = {0.0, 0.8 * p, 1.55 * p};
        prof.stiffness = {{1.5e8, 1e8 / p, 0.0, 0.0}, {2.3e8, -1e8 / p, 0.0, 0.0}};
        prof.error = {{1e-6, 1e-6 / p, 0.0, 0.0}, {1.8e-6, 0.0, -2e-6 / (p * p), 0.0}};
        GearMeshSpec s = spec_for(prof, zp, 31);
        s.error_in_damping = true;
        s.geometric = geometric;
        s.pressure_angle = 20.0 * kPi / 180.0;
        s.contact_start = 0.006;
        m.add_gear_mesh("mesh", "pinion", "gear", s, "yp", "yg");
        Network net(m);
        REQUIRE(net.num_states() == 10);
        // Pinion ahead of the gear: contact on the drive flank.
        const std::vector<double> y = {1e-3, 4e-3, 1e-3, 1e-6, -2e-6, 0.2, 0.1, -0.05, 1e-3, 2e-3};
        check_jacobian(net, y, geometric ? (6.57 * p - 4e-3) / w : 0.0123);
        CHECK(net.modes()[0] == 0);  // the spring
    }
}

TEST_CASE("simulation: the force follows k(phi) of the imposed pinion angle at every sample") {
    // Pinion and gear prescribed: the pinion's speed oscillates by +-30 %, the gear keeps
    // the mesh loaded by a deflection that varies slowly. The mesh force must be
    // k(phi(t)) (delta(t) - b/2) + c(phi) delta'(t) at every output sample, including those
    // right after the stiffness jumps: the events and the phase lock together.
    Model m;
    m.add_inertia("pinion", 1e-4);
    m.add_inertia("gear", 3e-4);
    m.add_mass("dummy", 1.0);  // a free DOF so the model can be simulated
    m.add_spring("dummy_spring", "dummy", "", 1e4, 1.0);
    const int zp = 20, zg = 31;
    const double rb1 = 0.03, rb2 = 0.0465, w = 200.0, k = 2e8, b = 1e-4, c = 300.0;
    const double amp = 0.3 * w / 40.0;  // angle amplitude of a 40 rad/s oscillation
    m.prescribe("pinion", 0.0, w, {{40.0, amp, 0.0}});
    // gear angle = (rb1 theta_p - delta(t)) / rb2 with delta = b/2 + 10 um + 4 um cos(7 t)
    const double d0 = 0.5 * b + 10e-6, d1 = 4e-6;
    m.prescribe("gear", -d0 / rb2, w * rb1 / rb2,
                {{40.0, amp * rb1 / rb2, 0.0}, {7.0, -d1 / rb2, 0.0}});
    GearMeshSpec s = spec_for(rectangular(k, 1.6, zp), zp, zg);
    s.base_radius_pinion = rb1;
    s.base_radius_gear = rb2;
    s.backlash = b;
    s.damping = c;
    s.phase_offset = 0.01;
    m.add_gear_mesh("mesh", "pinion", "gear", s);
    SimulationOptions opt;
    opt.t_end = 0.2;
    opt.dt = 1e-5;
    opt.max_step = 1e-4;
    const Solution sol = simulate(m, opt);
    REQUIRE(sol.ok());
    const double p = 2.0 * kPi / zp;
    const long mesh = 1;
    double worst = 0.0;
    long right_after = 0;
    for (long i = 0; i < sol.filled; ++i) {
        const double t = sol.t[i];
        const double theta = w * t + amp * std::cos(40.0 * t);
        const double phi = theta + 0.01;
        const double frac = phi / p - std::floor(phi / p);
        const double kk = frac < 0.6 ? 2 * k : k;
        const double delta = d0 + d1 * std::cos(7.0 * t);
        const double rate = -7.0 * d1 * std::sin(7.0 * t);
        const double fc = kk * (delta - 0.5 * b), fd = kk * c / (1.6 * k) * rate;
        const double expected = fc + std::min(fc, fd);
        worst = std::max(worst, std::abs(sol.force[mesh * sol.capacity + i] - expected));
        const double dist = std::min(frac, std::abs(frac - 0.6));
        if (dist < 0.01) ++right_after;
    }
    CHECK(right_after > 20);  // samples this close to a jump were checked
    CHECK(worst < 1e-6 * k * 10e-6);
    // Two events per mesh period (entry and exit), each a re-initialization; the contact
    // never changes, so the event list is empty.
    const double turns = (w * 0.2 + amp * (std::cos(40.0 * 0.2) - 1.0)) / p;
    CHECK(sol.events.empty());
    CHECK(std::abs(static_cast<double>(sol.stats.reinitializations) - 2.0 * turns) <= 2.0);
    for (long i = 0; i < sol.filled; ++i) CHECK(sol.mode[mesh * sol.capacity + i] == 1);
}

TEST_CASE("mesh offset: jumps are surfaces, the mode holds the interval, the law continues it") {
    const int zp = 19;
    const double p = 2.0 * kPi / zp;
    GearMeshSpec s = spec_for(rectangular(2e8, 1.6, zp), zp, 31);
    s.rack = true;
    s.base_radius_gear = 0.0;  // unused for a rack
    s.lateral = {{1, -0.9397}};
    // Error ramp over [0, 2p], then a step of 3 um in the error and 4 um in the backlash.
    s.offset.knots = {0.0, 2.0 * p, 5.0 * p};
    s.offset.error = {{0.0, 1e-6 / p, 0.0, 0.0}, {5e-6, 0.0, 0.0, 0.0}};
    s.offset.backlash = {{0.0, 0.0, 0.0, 0.0}, {4e-6, 1e-6 / p, 0.0, 0.0}};
    s.rack_errors = {1e-6, -2e-6, 3e-6};
    s.rack_first_tooth = 4;
    GearMesh g("mesh", 0, -1, s);
    REQUIRE(g.terms().size() == 2);  // the pinion and the rack: no gear DOF
    REQUIRE(g.offset_jumps().size() == 1);
    CHECK(g.offset_jumps()[0] == doctest::Approx(2.0 * p));
    double e, b;
    g.offset_at(1.0 * p, &e, &b);
    CHECK(e == doctest::Approx(1e-6));
    CHECK(b == doctest::Approx(0.0));
    g.offset_at(3.0 * p, &e, &b);
    CHECK(e == doctest::Approx(5e-6));
    CHECK(b == doctest::Approx(5e-6));
    g.offset_at(9.0 * p, &e, &b);  // constant beyond the last knot
    CHECK(b == doctest::Approx(7e-6));
    // The offset surface is the last; its crossing direction decides the interval.
    std::vector<int> cross(g.num_surfaces(), 0);
    const int last = g.num_surfaces() - 1;
    std::vector<double> gv(g.num_surfaces());
    g.surfaces(at(0.0, 0.0, 2.0 * p, 1.0, 0), gv.data());
    CHECK(gv[last] == doctest::Approx(0.0).scale(1.0));
    cross[last] = +1;
    CHECK(g.offset_interval(g.mode_for(at(0.0, 0.0, 2.0 * p, 1.0, 0), cross.data())) == 1);
    cross[last] = -1;
    CHECK(g.offset_interval(g.mode_for(at(0.0, 0.0, 2.0 * p, -1.0, 0), cross.data())) == 0);
    std::vector<int> none(g.num_surfaces(), 0);
    const int before = g.mode_for(at(0.0, 0.0, 1.9 * p, 1.0, 0), none.data());
    REQUIRE(g.offset_interval(before) == 0);
    // Derivatives against finite differences in both intervals, across the jump.
    for (double at_phi : {1.5 * p, 2.0 * p + 0.01 * p, 3.3 * p})
        for (int f : {-1, 1}) {
            std::vector<int> fl(g.slots(), f);
            const int mode = mode_with(g, at_phi, fl);
            for (double delta : {0.5e-4 + 9e-6, -0.5e-4 - 9e-6})
                check_partials(g, at(delta, 0.002, at_phi, 40.0, mode));
        }
    // Rack tooth errors: pair n uses rack_errors[n - 4], the end values beyond.
    GearMeshSpec plain = s;
    plain.offset = MeshOffset{};
    GearMesh h("mesh", 0, -1, plain);
    auto force_at = [&](double phi_c) {
        std::vector<int> fl(h.slots(), 1);
        return h.evaluate(at(0.5e-4 + 10e-6, 0.0, phi_c, 0.0, mode_with(h, phi_c, fl))).force;
    };
    // In single contact (local phase 0.7 p .. p of one pair) the force is k (10 um - e_n).
    CHECK(force_at(5.8 * p) == doctest::Approx(2e8 * (10e-6 + 2e-6)));  // pair 5: -2 um
    CHECK(force_at(0.8 * p) == doctest::Approx(2e8 * (10e-6 - 1e-6)));  // pair 0: first value
    CHECK(force_at(9.8 * p) == doctest::Approx(2e8 * (10e-6 - 3e-6)));  // pair 9: last value
}

TEST_CASE("mesh offset validation") {
    GearMeshSpec s = spec_for(rectangular(2e8, 1.6, 20));
    s.offset.knots = {0.0, 1.0};
    s.offset.error = {{0.0, 0.0, 0.0, 0.0}};
    s.offset.backlash = {{0.0, -2e-4, 0.0, 0.0}};  // closes the 1e-4 backlash
    CHECK_THROWS_WITH_AS(GearMesh("m", 0, 1, s), doctest::Contains("closes the backlash"),
                         std::invalid_argument);
    s.offset.backlash = {{0.0, 0.0, 0.0, 0.0}};
    s.offset.knots = {0.0, 0.0};
    CHECK_THROWS_WITH_AS(GearMesh("m", 0, 1, s), doctest::Contains("offset knots must increase"),
                         std::invalid_argument);
}

TEST_CASE("size limits are checked before allocating: teeth, contact ratio") {
    GearMeshSpec s = spec_for(rectangular(2e8, 1.6, 20));
    s.teeth_gear = INT_MAX;  // 24 GB of per-tooth tables before the limit (issue #21)
    CHECK_THROWS_WITH_AS(GearMesh("mesh", 0, 1, s), doctest::Contains("at most 100000 teeth"),
                         std::invalid_argument);
    GearMeshSpec wide = spec_for(rectangular(2e8, 11.0, 20));
    CHECK_THROWS_WITH_AS(GearMesh("mesh", 0, 1, wide), doctest::Contains("at most 10"),
                         std::invalid_argument);
}
