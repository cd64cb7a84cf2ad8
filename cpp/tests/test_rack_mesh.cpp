// The rack mesh's assembly (rack_mesh.hpp): per-pair errors and the centre-distance
// offset against a case worked by hand, the exact offset cubics against the
// centre-distance function itself (on a dense grid, and in value and slope at every
// knot), the element against one built from explicit arrays (a Vandermonde fit of the
// offset), the DOF terms, and every field's validation.
#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "gearcore/elements/gear_mesh.hpp"
#include "gearcore/elements/rack_mesh.hpp"
#include "gearcore/model.hpp"
#include "gearcore/simulate.hpp"
#include "jacobian_check.hpp"
#include "network.hpp"

using namespace gearcore;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A 20-tooth gear of pitch radius 50 mm on a rack (pitch 2 pi r / z = 15.7 mm), 20 deg,
// a rectangular-wave pair of contact ratio 1.6, pair 0 on rack tooth 3.
RackMeshSpec base_spec() {
    RackMeshSpec s;
    s.teeth = 20;
    s.pitch_radius = 0.05;
    s.pressure_angle = 20.0 * kPi / 180.0;
    s.base_radius = s.pitch_radius * std::cos(s.pressure_angle);
    s.rack_pitch = 2.0 * kPi * s.pitch_radius / s.teeth;
    s.pitch_point_phase = 0.1;
    s.face_width = 0.02;
    const double p = 2.0 * kPi / s.teeth;
    s.profile = PairProfile{{0.0, 1.6 * p}, {{2e8, 0.0, 0.0, 0.0}}, {{0.0, 0.0, 0.0, 0.0}}};
    s.backlash = 1e-4;
    s.damping = 300.0;
    s.rack_tooth = 3;
    return s;
}

Model rack_model() {
    Model m;
    m.add_inertia("gear", 0.01);
    m.add_mass("rack", 30.0);
    m.add_mass("carrier", 20.0);
    m.add_mass("normal", 5.0);
    m.add_mass("slider", 2.0);
    return m;
}

const GearMesh& mesh_of(const Model& m, const std::string& name) {
    const auto* g = dynamic_cast<const GearMesh*>(m.elements()[m.element_index(name)].get());
    REQUIRE(g != nullptr);
    return *g;
}

bool message_has(const std::function<void()>& f, const std::string& text) {
    try {
        f();
    } catch (const std::invalid_argument& e) {
        const std::string what = e.what();
        if (what.find(text) != std::string::npos) return true;
        MESSAGE("message without '" << text << "': " << what);
        return false;
    }
    MESSAGE("no std::invalid_argument (expected one naming '" << text << "')");
    return false;
}

}  // namespace

TEST_CASE("rack mesh: per-pair errors and the offset equal a case worked by hand") {
    RackMeshSpec s = base_spec();
    // Unsorted on purpose; the zero deviation is none (it must not widen the span).
    s.pitch_deviations = {{7, -2e-5}, {5, 1e-5}, {40, 0.0}};
    s.centre_steps = {{2.5 * s.rack_pitch, 1e-5}};
    s.centre_drifts = {{0.0, s.rack_pitch, -4e-5}};
    const GearMeshSpec g = rack_gear_mesh_spec(s, "rack mesh 'hand'");
    const double ca = std::cos(s.pressure_angle), sa = std::sin(s.pressure_angle);

    CHECK(g.rack);
    CHECK(g.base_radius_pinion == s.base_radius);
    CHECK(g.teeth_pinion == 20);
    CHECK(g.lateral.empty());  // the DOFs are the model's business
    // Rack teeth 8 (the last deviated + 1) down to 4 (the first - 1), pairs n ascending
    // from n = rack_tooth - 8 = -5: P_8 = P_7 = f_5 + f_7, P_6 = P_5 = f_5, P_4 = 0.
    CHECK(g.rack_first_tooth == -5);
    const double f5 = 1e-5, f57 = 1e-5 + -2e-5;
    const std::vector<double> expected{ca * f57, ca * f57, ca * f5, ca * f5, ca * 0.0};
    CHECK(g.rack_errors == expected);

    // Knots x = 0, pitch, 2.5 pitch map to phi = s_P + (3 pitch - x)/r = s_P + {3, 2, 0.5} p;
    // sorted, with one period of padding each side.
    const double p = 2.0 * kPi / 20, sp = s.pitch_point_phase;
    const std::vector<double> knots{sp - 0.5 * p, sp + 0.5 * p, sp + 2.0 * p, sp + 3.0 * p,
                                    sp + 4.0 * p};
    REQUIRE(g.offset.knots.size() == knots.size());
    for (size_t i = 0; i < knots.size(); ++i)
        CHECK(g.offset.knots[i] == doctest::Approx(knots[i]).epsilon(1e-14));
    REQUIRE(g.offset.backlash.size() == 4);
    REQUIRE(g.offset.error.size() == 4);
    for (const auto& e : g.offset.error) CHECK(e == std::array<double, 4>{0.0, 0.0, 0.0, 0.0});
    // Before x = 2.5 pitch down the rack: the step and the whole drift; then the drift
    // alone; then its ramp, w = 1 - (r/pitch) u: S(w) = 1 - 3 (r/pitch)^2 u^2 +
    // 2 (r/pitch)^3 u^3; beyond x = 0 nothing.
    const double k = 2.0 * sa, q = s.pitch_radius / s.rack_pitch;
    const std::vector<std::array<double, 4>> cubics{
        {k * (1e-5 - 4e-5), 0.0, 0.0, 0.0},
        {k * -4e-5, 0.0, 0.0, 0.0},
        {k * -4e-5, 0.0, k * 12e-5 * q * q, k * -8e-5 * q * q * q},
        {0.0, 0.0, 0.0, 0.0}};
    for (size_t i = 0; i < 4; ++i)
        for (size_t c = 0; c < 4; ++c) {
            // Each coefficient relative to its own size (q^c u^c is O(1) over an interval).
            const double scale = k * 4e-5 * std::pow(q, static_cast<double>(c));
            CHECK(std::abs(g.offset.backlash[i][c] - cubics[i][c]) <= 1e-13 * scale);
        }
    // The helpers the offset came from.
    CHECK(rack_tooth_position(s, 4) == 0.0);
    CHECK(rack_tooth_position(s, 6) == f5);
    CHECK(rack_tooth_position(s, 1000) == f57);
    CHECK(rack_centre_distance(s, 2.5 * s.rack_pitch) == 1e-5 - 4e-5);  // from the step on
    CHECK(rack_centre_distance(s, 0.5 * s.rack_pitch) == doctest::Approx(-2e-5).epsilon(1e-15));
    CHECK(rack_centre_knots(s) == std::vector<double>{0.0, s.rack_pitch, 2.5 * s.rack_pitch});
}

TEST_CASE("rack mesh: the exact offset cubics reproduce the centre distance") {
    // Overlapping drifts of both signs, steps inside and outside them, pair 0 far along
    // the rack (j0 = 37): the mesh's offset at the contact position against Delta a
    // itself, on a dense grid of mesh phases.
    RackMeshSpec s = base_spec();
    s.rack_tooth = 37;
    const double t = s.rack_pitch;
    s.centre_steps = {{4.5 * t, 2e-5}, {12.5 * t, -3e-5}, {30.5 * t, 1e-5}};
    s.centre_drifts = {{2.0 * t, 20.0 * t, 1.5e-4},
                       {8.0 * t, 11.0 * t, -1e-4},
                       {10.0 * t, 35.0 * t, 6e-5},
                       {-3.0 * t, 1.0 * t, 2e-5}};
    Model m = rack_model();
    m.add_rack_mesh("mesh", "gear", s);
    const GearMesh& g = mesh_of(m, "mesh");
    const double sa = std::sin(s.pressure_angle);
    double worst = 0.0, scale = 0.0;
    const int n = 20000;
    for (int i = 0; i <= n; ++i) {
        const double xi = (-6.0 + 46.0 * i / n) * t + 1e-9;  // off the knots themselves
        const double phi =
            s.pitch_point_phase + (static_cast<double>(s.rack_tooth) * t - xi) / s.pitch_radius;
        double e, b;
        g.offset_at(phi, &e, &b);
        CHECK(e == 0.0);
        const double xi_back =
            static_cast<double>(s.rack_tooth) * t - s.pitch_radius * (phi - s.pitch_point_phase);
        const double want = 2.0 * sa * rack_centre_distance(s, xi_back);
        worst = std::max(worst, std::abs(b - want));
        scale = std::max(scale, std::abs(want));
    }
    MESSAGE("max |offset - 2 sin(alpha) Delta a| / max |2 sin(alpha) Delta a| = " << worst / scale);
    // Rounding only: the cubic sums a few terms of size |Delta a| in double.
    CHECK(worst <= 2e-15 * scale);
    // One event per step, none at a drift's ends (the cubics join there continuously).
    CHECK(g.offset_jumps().size() == 3);
}

TEST_CASE("rack mesh: without errors there is no offset and no per-pair error") {
    RackMeshSpec s = base_spec();
    const GearMeshSpec g = rack_gear_mesh_spec(s, "here");
    CHECK(g.rack_errors.empty());
    CHECK(g.rack_first_tooth == 0);
    CHECK(g.offset.knots.empty());
    s.pitch_deviations = {{3, 0.0}};  // a zero deviation is none
    CHECK(rack_gear_mesh_spec(s, "here").rack_errors.empty());
}

TEST_CASE("rack mesh: delta's terms are the gear, rack, carrier, normal and extra DOFs") {
    RackMeshSpec s = base_spec();
    s.rack = "rack";
    s.carrier = "carrier";
    s.normal = "normal";
    s.extra_terms = {{"slider", 0.25}};
    Model m = rack_model();
    m.add_rack_mesh("mesh", "gear", s);
    const GearMesh& g = mesh_of(m, "mesh");
    const double ca = std::cos(s.pressure_angle), sa = std::sin(s.pressure_angle);
    const std::vector<Term>& terms = g.terms();
    REQUIRE(terms.size() == 5);
    CHECK(terms[0].dof == m.dof_index("gear"));
    CHECK(terms[0].coef == s.base_radius);
    CHECK(terms[1].dof == m.dof_index("rack"));
    CHECK(terms[1].coef == -ca);
    CHECK(terms[2].dof == m.dof_index("carrier"));
    CHECK(terms[2].coef == ca);
    CHECK(terms[3].dof == m.dof_index("normal"));
    CHECK(terms[3].coef == sa);
    CHECK(terms[4].dof == m.dof_index("slider"));
    CHECK(terms[4].coef == 0.25);
    CHECK(g.phase_dof() == m.dof_index("gear"));
    CHECK(std::string(g.kind()) == "gear_mesh");

    // Only the carrier: the gear and one translation.
    RackMeshSpec c = base_spec();
    c.carrier = "carrier";
    m.add_rack_mesh("mesh2", "gear", c);
    CHECK(mesh_of(m, "mesh2").terms().size() == 2);
}

TEST_CASE("rack mesh: the DOFs are checked") {
    Model m = rack_model();
    const RackMeshSpec s = base_spec();
    auto with = [&](const std::function<void(RackMeshSpec&)>& change,
                    const std::string& gear = "gear") {
        RackMeshSpec t = s;
        change(t);
        return [&m, t, gear] { m.add_rack_mesh("mesh", gear, t); };
    };
    CHECK(message_has(with([](RackMeshSpec&) {}, "rack"), "gear 'rack' must be a rotational"));
    CHECK(message_has(with([](RackMeshSpec&) {}, "nope"), "unknown DOF 'nope'"));
    CHECK(message_has(with([](RackMeshSpec& t) { t.carrier = "gear"; }),
                      "carrier 'gear' must be a translational"));
    CHECK(message_has(with([](RackMeshSpec& t) { t.rack = "nope"; }), "unknown DOF 'nope'"));
    CHECK(message_has(with([](RackMeshSpec& t) {
                          t.rack = "carrier";
                          t.carrier = "carrier";
                      }),
                      "carrier 'carrier' is already one of the mesh's DOFs"));
    CHECK(message_has(with([](RackMeshSpec& t) {
                          t.normal = "slider";
                          t.extra_terms = {{"slider", 1.0}};
                      }),
                      "extra_terms[0] DOF 'slider' is already"));
    CHECK(message_has(with([](RackMeshSpec& t) { t.extra_terms = {{"gear", 1.0}}; }),
                      "extra_terms[0] DOF 'gear' must be a translational"));
    CHECK(message_has(with([](RackMeshSpec& t) { t.extra_terms = {{"slider", NAN}}; }),
                      "extra_terms[0] coefficient must be finite"));
    m.add_rack_mesh("mesh", "gear", s);
    CHECK(message_has(with([](RackMeshSpec&) {}), "name 'mesh' is already used"));
}

TEST_CASE("rack mesh: every field is validated, the message naming it") {
    const RackMeshSpec s = base_spec();
    auto check = [&](const std::function<void(RackMeshSpec&)>& change, const std::string& text) {
        RackMeshSpec t = s;
        change(t);
        return message_has([&] { rack_gear_mesh_spec(t, "rack mesh 'm'"); },
                           "rack mesh 'm': " + text);
    };
    CHECK(check([](RackMeshSpec& t) { t.base_radius = -1.0; }, "base_radius must be a positive"));
    CHECK(check([](RackMeshSpec& t) { t.base_radius *= 1.01; }, "base_radius 0.04"));
    CHECK(check([](RackMeshSpec& t) { t.pitch_radius = NAN; }, "pitch_radius must be a positive"));
    CHECK(check([](RackMeshSpec& t) { t.teeth = 0; },
                "teeth must be an integer in [1, 100000], got 0"));
    CHECK(check([](RackMeshSpec& t) { t.teeth = 200000; }, "teeth must be an integer"));
    CHECK(check([](RackMeshSpec& t) { t.pressure_angle = 2.0; },
                "pressure_angle must lie in (0, pi/2) rad, got 2"));
    CHECK(check([](RackMeshSpec& t) { t.rack_pitch = 0.0; }, "rack_pitch must be a positive"));
    CHECK(check([](RackMeshSpec& t) { t.rack_pitch *= 1.001; }, "rack_pitch 0.0157"));
    CHECK(check([](RackMeshSpec& t) { t.pitch_point_phase = INFINITY; },
                "pitch_point_phase must be finite"));
    CHECK(check([](RackMeshSpec& t) { t.face_width = 0.0; }, "face_width must be a positive"));
    CHECK(check([](RackMeshSpec& t) { t.backlash = -1e-6; }, "backlash must be a non-negative"));
    CHECK(check([](RackMeshSpec& t) { t.damping = -1.0; }, "damping must be a non-negative"));
    CHECK(check([](RackMeshSpec& t) { t.law = static_cast<ContactLaw>(7); }, "law must be"));
    CHECK(check([](RackMeshSpec& t) { t.phase_offset = NAN; }, "phase_offset must be finite"));
    CHECK(check([](RackMeshSpec& t) { t.rack_tooth = 1L << 60; }, "rack_tooth must lie within"));
    CHECK(check([](RackMeshSpec& t) { t.jump_threshold = -0.1; }, "jump_threshold must be"));
    CHECK(check([](RackMeshSpec& t) { t.jump_width = 0.9; }, "jump_width must lie in"));
    CHECK(check([](RackMeshSpec& t) { t.max_teeth = 0; }, "max_teeth must be positive"));
    CHECK(check([](RackMeshSpec& t) { t.pitch_deviations = {{1, 1e-6}, {1L << 60, 1e-6}}; },
                "pitch_deviations[1] tooth must lie within"));
    CHECK(check([](RackMeshSpec& t) { t.pitch_deviations = {{1, NAN}}; },
                "pitch_deviations[0] deviation must be finite"));
    CHECK(check(
        [](RackMeshSpec& t) { t.pitch_deviations = {{4, 1e-3}}; },
        "pitch_deviations[0] (tooth 4) deviation = 0.001 m exceeds the limit 0.05 x rack_pitch"));
    CHECK(check([](RackMeshSpec& t) { t.pitch_deviations = {{4, 1e-6}, {2, 1e-6}, {4, 2e-6}}; },
                "pitch_deviations[0] and pitch_deviations[2] are both for tooth 4"));
    CHECK(check(
        [](RackMeshSpec& t) {
            for (long j = 0; j < 3; ++j) t.pitch_deviations.push_back({j, 7e-4});
        },
        "pitch_deviations: the cumulative tooth position error reaches"));
    CHECK(check([](RackMeshSpec& t) { t.pitch_deviations = {{-5, 1e-6}, {200000, -1e-6}}; },
                "pitch_deviations: the deviated rack teeth -5..200000 need 200008 per-pair "
                "errors, above the limit max_teeth = 100000"));
    CHECK(check(
        [](RackMeshSpec& t) {
            t.max_teeth = 10;
            t.pitch_deviations = {{0, 1e-6}, {8, -1e-6}};
        },
        "pitch_deviations: the deviated rack teeth 0..8 need 11 per-pair errors, above the "
        "limit max_teeth = 10"));
    CHECK(check([](RackMeshSpec& t) { t.centre_steps = {{NAN, 1e-6}}; },
                "centre_steps[0] position must be finite"));
    CHECK(check([](RackMeshSpec& t) { t.centre_steps = {{0.0, 1e-6}, {0.1, INFINITY}}; },
                "centre_steps[1] step must be finite"));
    CHECK(check([](RackMeshSpec& t) { t.centre_drifts = {{NAN, 1.0, 1e-6}}; },
                "centre_drifts[0] start must be finite"));
    CHECK(check([](RackMeshSpec& t) { t.centre_drifts = {{0.0, NAN, 1e-6}}; },
                "centre_drifts[0] end must be finite"));
    CHECK(check([](RackMeshSpec& t) { t.centre_drifts = {{0.0, 1.0, NAN}}; },
                "centre_drifts[0] change must be finite"));
    CHECK(check([](RackMeshSpec& t) { t.centre_drifts = {{0.2, 0.1, 1e-6}}; },
                "centre_drifts[0]: the end 0.10000000000000001 m must lie beyond the start 0.2"));
    CHECK(check(
        [](RackMeshSpec& t) {
            t.centre_steps = {{0.0, 5e-4}};
            t.centre_drifts = {{0.0, 1.0, -5e-4}};
        },
        "centre_steps and centre_drifts: the centre-distance deviation can reach 0.001 m"));
    // A deviation that closes the backlash somewhere along the rack: b + 2 sin(alpha) da < 0.
    CHECK(check([](RackMeshSpec& t) { t.centre_steps = {{0.02, -2e-4}}; },
                "the centre-distance deviation closes the backlash 0.0001 m"));
    CHECK(check([](RackMeshSpec& t) { t.centre_drifts = {{0.0, 0.1, -2e-4}}; },
                "the centre-distance deviation closes the backlash 0.0001 m"));
    // A closing that is exactly zero is allowed (a zero-backlash rack far along).
    RackMeshSpec ok = s;
    ok.backlash = 2.0 * std::sin(s.pressure_angle) * 2e-4;
    ok.centre_steps = {{0.02, -2e-4}};
    CHECK_NOTHROW(rack_gear_mesh_spec(ok, "here"));
    // The profile: GearMesh's checks, through Model::add_rack_mesh.
    Model m = rack_model();
    RackMeshSpec bad = s;
    bad.profile.knots = {0.0};
    CHECK(message_has([&] { m.add_rack_mesh("mesh", "gear", bad); },
                      "gear mesh 'mesh': profile needs at least two knots"));
}

namespace {

using Cubic4 = std::array<double, 4>;

// The seed's kind of rack (seeds/002; module 8, 19 teeth, 20 deg) with every kind of
// error near pair 0 (rack tooth 2): a pitch gap spread to its neighbours, two
// overlapping drifts of opposite sign, steps inside and outside them.
RackMeshSpec seed_spec() {
    RackMeshSpec s;
    s.teeth = 19;
    s.pitch_radius = 0.5 * 19 * 8e-3;
    s.pressure_angle = 20.0 * kPi / 180.0;
    s.base_radius = s.pitch_radius * std::cos(s.pressure_angle);
    s.rack_pitch = kPi * 8e-3;
    s.pitch_point_phase = 0.37;
    s.face_width = 0.03;
    const double p = 2.0 * kPi / s.teeth;
    s.profile = PairProfile{{0.0, 0.6 * p, p, 1.6 * p},
                            {{2e8, 0.0, 0.0, 0.0}, {4e8, 0.0, 0.0, 0.0}, {2e8, 0.0, 0.0, 0.0}},
                            {{0.0, 0.0, 0.0, 0.0}, {0.0, 0.0, 0.0, 0.0}, {0.0, 0.0, 0.0, 0.0}}};
    s.backlash = 1e-4;
    s.damping = 2e3;
    s.rack_tooth = 2;
    const double t = s.rack_pitch;
    s.pitch_deviations = {{3, 2e-5}, {2, 1e-5}, {4, 1e-5}, {6, -3e-6}};
    s.centre_steps = {{1.5 * t, 5e-6}, {4.5 * t, -4e-6}, {-2.5 * t, 3e-6}};
    s.centre_drifts = {{0.0, 3.0 * t, -8e-6}, {2.0 * t, 6.0 * t, 1.1e-5}};
    return s;
}

double poly(const Cubic4& c, double u) { return c[0] + u * (c[1] + u * (c[2] + u * c[3])); }
double poly_d(const Cubic4& c, double u) { return c[1] + u * (2.0 * c[2] + u * 3.0 * c[3]); }

// 2 sin(alpha) Delta a and its phi-derivative at mesh phase phi, in long double (64-bit
// mantissa: 11 bits beyond double, so the reference's own rounding is negligible at the
// double ulp level): steps and ramp membership by xi_mid (inside the interval, as the
// offset's piece), the smoothstep at xi(phi) itself.
void reference(const RackMeshSpec& s, long double phi, long double xi_mid, long double* value,
               long double* slope) {
    const long double r = s.pitch_radius;
    const long double xi = static_cast<long double>(s.rack_tooth) * s.rack_pitch -
                           r * (phi - static_cast<long double>(s.pitch_point_phase));
    long double v = 0.0L, d = 0.0L;
    for (const RackCentreStep& st : s.centre_steps)
        if (xi_mid >= st.position) v += st.step;
    for (const RackCentreDrift& dr : s.centre_drifts) {
        const long double width = static_cast<long double>(dr.end) - dr.start;
        const long double w_mid = (xi_mid - dr.start) / width;
        if (w_mid <= 0.0L) continue;
        if (w_mid >= 1.0L) {
            v += dr.change;
            continue;
        }
        const long double w = std::clamp((xi - dr.start) / width, 0.0L, 1.0L);
        v += dr.change * w * w * (3.0L - 2.0L * w);
        d += dr.change * 6.0L * w * (1.0L - w) * (-r / width);  // dw/dphi = -r / width
    }
    const long double k = 2.0L * std::sin(static_cast<long double>(s.pressure_angle));
    *value = k * v;
    *slope = k * d;
}

// The per-pair errors and offset as explicit arrays, assembled independently of
// rack_gear_mesh_spec (plain loops, and a 4 x 4 Vandermonde fit of each offset piece at
// u = h (0.1, 0.4, 0.7, 0.95)), for a GearMesh built generically (Model::add_element).
GearMeshSpec explicit_arrays(const RackMeshSpec& s, const std::vector<Term>& terms) {
    const double ca = std::cos(s.pressure_angle), sa = std::sin(s.pressure_angle);
    GearMeshSpec g;
    g.base_radius_pinion = s.base_radius;
    g.base_radius_gear = 0.0;
    g.teeth_pinion = s.teeth;
    g.teeth_gear = 1;
    g.profile = s.profile;
    g.backlash = s.backlash;
    g.damping = s.damping;
    g.law = s.law;
    g.phase_offset = s.phase_offset;
    g.face_width = s.face_width;
    g.error_in_damping = s.error_in_damping;
    g.jump_threshold = s.jump_threshold;
    g.jump_width = s.jump_width;
    g.lateral = terms;
    g.rack = true;
    std::vector<RackPitchDeviation> dev = s.pitch_deviations;
    std::sort(dev.begin(), dev.end(), [](const RackPitchDeviation& a, const RackPitchDeviation& b) {
        return a.tooth < b.tooth;
    });
    if (!dev.empty()) {
        for (long j = dev.back().tooth + 1; j > dev.front().tooth - 2; --j) {
            double pj = 0.0;  // numpy's cumsum: in tooth order from 0.0
            for (const RackPitchDeviation& d : dev)
                if (d.tooth <= j) pj += d.deviation;
            g.rack_errors.push_back(ca * pj);
        }
        g.rack_first_tooth = s.rack_tooth - (dev.back().tooth + 1);
    }
    const std::vector<double> xk = rack_centre_knots(s);
    if (!xk.empty()) {
        const double j0_pitch = static_cast<double>(s.rack_tooth) * s.rack_pitch;
        std::vector<double> phis;
        for (double x : xk) phis.push_back(s.pitch_point_phase + (j0_pitch - x) / s.pitch_radius);
        std::sort(phis.begin(), phis.end());
        const double p = 2.0 * kPi / s.teeth;
        g.offset.knots.push_back(phis.front() - p);
        g.offset.knots.insert(g.offset.knots.end(), phis.begin(), phis.end());
        g.offset.knots.push_back(phis.back() + p);
        for (size_t i = 0; i + 1 < g.offset.knots.size(); ++i) {
            const double lo = g.offset.knots[i], h = g.offset.knots[i + 1] - lo;
            Eigen::Matrix4d v;
            Eigen::Vector4d y;
            const double fr[4] = {0.1, 0.4, 0.7, 0.95};
            for (int q = 0; q < 4; ++q) {
                const double u = h * fr[q];
                v.row(q) << 1.0, u, u * u, u * u * u;
                y[q] = 2.0 * sa *
                       rack_centre_distance(
                           s, j0_pitch - s.pitch_radius * (lo + u - s.pitch_point_phase));
            }
            const Eigen::Vector4d c = v.partialPivLu().solve(y);
            g.offset.backlash.push_back({c[0], c[1], c[2], c[3]});
            g.offset.error.push_back({0.0, 0.0, 0.0, 0.0});
        }
    }
    return g;
}

Model seed_model() {
    Model m;
    m.add_inertia("gear", 0.01);
    m.add_mass("rack", 30.0);
    m.add_mass("carrier", 20.0);
    m.add_mass("normal", 5.0);
    m.add_mass("slider", 2.0);
    // The gear rolls at 0.5 m/s along the rack (theta = -xi / r), the carrier follows it
    // under a push, the rack and the gear centre's approach on stiff guides.
    const double v = 0.5, r = 0.5 * 19 * 8e-3;
    m.prescribe("gear", 0.0, -v / r, {});
    m.set_speed("carrier", v);
    m.add_spring("rack_guide", "rack", "", 5e8, 2e3);
    m.add_spring("normal_guide", "normal", "", 5e8, 2e3);
    m.add_spring("slider_spring", "slider", "", 1e6, 50.0);
    m.add_load("push", "carrier", 2000.0, {});
    return m;
}

// Every output sample of two runs, bit for bit; else the largest difference relative to
// the signal's range, per quantity.
struct Comparison {
    bool identical = true;
    double position = 0.0, velocity = 0.0, force = 0.0;
};

double range_of(const std::vector<double>& x, size_t first, size_t n) {
    const auto [lo, hi] = std::minmax_element(x.begin() + first, x.begin() + first + n);
    return *hi - *lo;
}

Comparison compare(const Solution& a, const Solution& b) {
    Comparison out;
    REQUIRE(a.ok());
    REQUIRE(b.ok());
    REQUIRE(a.filled == b.filled);
    out.identical = a.position == b.position && a.velocity == b.velocity && a.force == b.force &&
                    a.events.size() == b.events.size();
    const size_t n = static_cast<size_t>(a.filled), cap = static_cast<size_t>(a.capacity);
    auto worst = [&](const std::vector<double>& x, const std::vector<double>& y, size_t rows) {
        double w = 0.0;
        for (size_t i = 0; i < rows; ++i) {
            const double scale = std::max(range_of(x, i * cap, n), 1e-300);
            for (size_t k = 0; k < n; ++k)
                w = std::max(w, std::abs(x[i * cap + k] - y[i * cap + k]) / scale);
        }
        return w;
    };
    // DOF 0 is the prescribed gear (identical by construction); the free DOFs follow.
    out.position = worst(a.position, b.position, a.dof_names.size());
    out.velocity = worst(a.velocity, b.velocity, a.dof_names.size());
    out.force = worst(a.force, b.force, a.element_names.size());
    return out;
}

}  // namespace

TEST_CASE(
    "rack mesh: the closed-form cubics meet the centre distance's value and slope at every knot") {
    // Each piece is the smoothstep's Taylor expansion about the piece's left knot: exact
    // in exact arithmetic. In double, at both ends of every piece, its value and slope
    // (d/dphi) against a long-double reference at the same phase. Not bit-exact, because
    // (1) the knot's position xi0 = j0 pitch - r (lo - s_P) and w0 = (xi0 - start)/width
    // are rounded: the expansion point moves by about ulp(|xi|)/width in w, here |xi| <= 7
    // pitches and width >= 3 pitches, so by about 2 ulp of w, which moves the value by up
    // to 1.5 times that of the drift's change (S' <= 1.5) and the slope c1 by up to 4
    // times that of the largest slope (|S''| / |S'|max = 6 / 1.5); and (2) Horner's three
    // multiply-adds at u = h round, their partial sums O(scale) since |w1 h| <= 1 inside a
    // ramp. Tolerance 4 ulp of the offset's scale (values) and of its largest slope
    // (slopes); measured 0.24 and 1.4 ulp (MESSAGE).
    const RackMeshSpec s = seed_spec();
    const GearMeshSpec g = rack_gear_mesh_spec(s, "here");
    const double sa = std::sin(s.pressure_angle), r = s.pitch_radius;
    double scale = 0.0, slope_scale = 0.0;
    for (const RackCentreStep& st : s.centre_steps) scale += 2.0 * sa * std::abs(st.step);
    for (const RackCentreDrift& d : s.centre_drifts) {
        scale += 2.0 * sa * std::abs(d.change);
        slope_scale += 2.0 * sa * std::abs(d.change) * 1.5 * r / (d.end - d.start);
    }
    const double eps = std::numeric_limits<double>::epsilon();
    const MeshOffset& off = g.offset;
    REQUIRE(off.knots.size() == 9);  // 7 distinct positions, padded by a period each side
    double worst_value = 0.0, worst_slope = 0.0;
    int in_ramp = 0;
    for (size_t i = 0; i + 1 < off.knots.size(); ++i) {
        const double lo = off.knots[i], hi = off.knots[i + 1], h = hi - lo;
        const long double mid = 0.5L * (static_cast<long double>(lo) + hi);
        const long double xi_mid = static_cast<long double>(s.rack_tooth) * s.rack_pitch -
                                   static_cast<long double>(r) * (mid - s.pitch_point_phase);
        const Cubic4& c = off.backlash[i];
        if (c[3] != 0.0) ++in_ramp;
        for (const auto& [phi, u] : {std::pair<double, double>{lo, 0.0}, {hi, h}}) {
            long double want, want_slope;
            reference(s, phi, xi_mid, &want, &want_slope);
            worst_value = std::max(worst_value, static_cast<double>(std::abs(poly(c, u) - want)));
            worst_slope =
                std::max(worst_slope, static_cast<double>(std::abs(poly_d(c, u) - want_slope)));
        }
        // Outside every ramp the piece is a constant, exactly.
        if (c[3] == 0.0) CHECK((c[1] == 0.0 && c[2] == 0.0));
    }
    CHECK(in_ramp == 5);  // the drifts cover 5 of the 8 pieces
    MESSAGE("at the knots: value off by "
            << worst_value / (eps * scale) << " ulp of the scale, slope by "
            << worst_slope / (eps * slope_scale) << " ulp of the largest slope");
    CHECK(worst_value <= 4.0 * eps * scale);
    CHECK(worst_slope <= 4.0 * eps * slope_scale);
}

TEST_CASE("rack mesh: the element equals a GearMesh built from explicit arrays") {
    // The same GearMesh from explicit arrays (explicit_arrays above, the generic
    // construction): the per-pair errors, knots and DOF terms must agree
    // bit for bit; the offset's pieces too where they are constants (a Vandermonde solve
    // of four equal values is exact: the first pivot is 1 and every elimination gives
    // exactly 0); inside the drifts' ramps the fit differs from the closed form by its
    // round-off. So does the simulation: bit-identical without drifts, within a stated
    // tolerance with them.
    RackMeshSpec s = seed_spec();
    s.rack = "rack";
    s.carrier = "carrier";
    s.normal = "normal";
    s.extra_terms = {{"slider", 0.1}};
    // At t = 0 (gear angle 0) the gear centre is 3 pitches before rack position 0: the
    // run (0.5 s at 0.5 m/s, 10 pitches) meets every error of seed_spec().
    const double xi0 = -3.0 * s.rack_pitch;
    s.phase_offset = s.pitch_point_phase +
                     (static_cast<double>(s.rack_tooth) * s.rack_pitch - xi0) / s.pitch_radius;
    const double ca = std::cos(s.pressure_angle), sa = std::sin(s.pressure_angle);
    auto both = [&](const RackMeshSpec& spec) {
        std::pair<Model, Model> out{seed_model(), seed_model()};
        out.first.add_rack_mesh("mesh", "gear", spec);
        Model& b = out.second;
        const std::vector<Term> terms{{b.dof_index("rack"), -ca},
                                      {b.dof_index("carrier"), ca},
                                      {b.dof_index("normal"), sa},
                                      {b.dof_index("slider"), 0.1}};
        b.add_element(std::make_unique<GearMesh>("mesh", b.dof_index("gear"), -1,
                                                 explicit_arrays(spec, terms)));
        // The carrier at its static deflection: the mesh stiffness of this profile is a
        // constant 4e8 N/m (two pairs at 2e8 or one at 4e8), the push 2000 N.
        for (Model* m : {&out.first, &out.second})
            m->set_initial("carrier", (0.5 * spec.backlash + 2000.0 / (ca * 4e8)) / ca,
                           std::nullopt);
        return out;
    };
    auto run = [](const Model& m) {
        SimulationOptions o;
        o.t_end = 0.5;
        o.dt = 1e-4;
        return simulate(m, o);
    };

    // The arrays themselves.
    {
        const auto [core, arrays] = both(s);
        const GearMeshSpec& a = mesh_of(core, "mesh").spec();
        const GearMeshSpec& b = mesh_of(arrays, "mesh").spec();
        CHECK(a.rack_errors == b.rack_errors);
        CHECK(a.rack_first_tooth == b.rack_first_tooth);
        CHECK(a.offset.knots == b.offset.knots);
        CHECK(a.offset.error == b.offset.error);
        REQUIRE(a.lateral.size() == b.lateral.size());
        for (size_t i = 0; i < a.lateral.size(); ++i) {
            CHECK(a.lateral[i].dof == b.lateral[i].dof);
            CHECK(a.lateral[i].coef == b.lateral[i].coef);
        }
        CHECK(a.teeth_gear == b.teeth_gear);
        CHECK(a.base_radius_gear == b.base_radius_gear);
        REQUIRE(a.offset.backlash.size() == b.offset.backlash.size());
        double worst = 0.0, scale = 0.0;
        for (size_t i = 0; i < a.offset.backlash.size(); ++i) {
            const Cubic4 &x = a.offset.backlash[i], &y = b.offset.backlash[i];
            if (x[3] == 0.0) {
                CHECK(x == y);  // a constant piece: the fit is exact
                continue;
            }
            // Each coefficient times h^k: its contribution over the piece.
            const double h = a.offset.knots[i + 1] - a.offset.knots[i];
            for (int k = 0; k < 4; ++k) {
                worst = std::max(worst, std::abs(x[k] - y[k]) * std::pow(h, k));
                scale = std::max(scale, std::abs(x[k]) * std::pow(h, k));
            }
        }
        MESSAGE("ramp pieces: closed form - Vandermonde fit, max |dc_k| h^k = "
                << worst << " m = " << worst / scale << " of the largest |c_k| h^k");
        CHECK(worst > 0.0);             // they are not the same numbers...
        CHECK(worst <= 1e-13 * scale);  // ...but agree to the fit's round-off
    }

    // Without drifts every array agrees bit for bit, and so does the simulation.
    RackMeshSpec steps = s;
    steps.centre_drifts.clear();
    {
        const auto [core, arrays] = both(steps);
        CHECK(mesh_of(core, "mesh").spec().offset.backlash ==
              mesh_of(arrays, "mesh").spec().offset.backlash);
        const Comparison c = compare(run(core), run(arrays));
        CHECK(c.identical);
    }

    // With them the offsets differ by the fit's round-off (about 1e-20 m here), which is
    // enough to change some of CVODE's step-size decisions (its error test compares
    // estimates with tolerances: a borderline step may go the other way), and from then
    // on the two runs take different steps. So they differ by the integration's error,
    // not by the round-off: every signal must differ by less than the run's own error,
    // estimated as its distance from the same model at 1/100 of the tolerance (measured:
    // 2 to 10 times less).
    {
        const auto [core, arrays] = both(s);
        const Solution a = run(core), b = run(arrays);
        SimulationOptions tight;
        tight.t_end = 0.5;
        tight.dt = 1e-4;
        tight.rtol = 1e-10;
        const Solution ref = simulate(core, tight);
        const Comparison c = compare(a, b);
        CHECK(!c.identical);
        CHECK(a.events.size() == b.events.size());
        const std::vector<std::pair<const char*, std::vector<double> Solution::*>> signals{
            {"position", &Solution::position},
            {"velocity", &Solution::velocity},
            {"force", &Solution::force}};
        const size_t n = static_cast<size_t>(a.filled), cap = static_cast<size_t>(a.capacity);
        for (const auto& [what, field] : signals) {
            const size_t rows =
                field == &Solution::force ? a.element_names.size() : a.dof_names.size();
            for (size_t i = 0; i < rows; ++i) {
                double paths = 0.0, own = 0.0;
                for (size_t k = 0; k < n; ++k) {
                    const double x = (a.*field)[i * cap + k];
                    paths = std::max(paths, std::abs(x - (b.*field)[i * cap + k]));
                    own = std::max(own, std::abs(x - (ref.*field)[i * cap + k]));
                }
                const std::string name =
                    field == &Solution::force ? a.element_names[i] : a.dof_names[i];
                INFO(what << " of " << name << ": the paths differ by " << paths
                          << ", the run's own error is " << own);
                CHECK(paths <= own);
            }
        }
        MESSAGE("with drifts: max difference / signal range: position "
                << c.position << ", velocity " << c.velocity << ", force " << c.force);
    }
}

TEST_CASE("geometric rack mesh: the Jacobian, lever arm included, against finite differences") {
    // States with a pair in corner contact: pair 0 just before its entry (the rack's
    // tip corner on the gear's flank) and, later, pair 0 just beyond the gear's tip. The
    // phase force (the corner's lever arm) enters the gear's row; central differences
    // of the derivatives check it with everything else.
    for (const double phi : {-0.02, 0.52}) {
        Model m = rack_model();
        RackMeshSpec s = base_spec();
        s.geometric = true;
        s.error_in_damping = true;
        s.rack_tooth = 0;
        s.centre_steps = {{-0.5 * s.rack_pitch, -20e-6}};  // every tooth from 0 down closer
        s.rack = "rack";
        s.carrier = "carrier";
        s.normal = "normal";
        m.add_rack_mesh("mesh", "gear", s);
        m.add_spring("hold_rack", "rack", "", 1e6, 10.0);
        m.add_spring("hold_carrier", "carrier", "", 1e6, 10.0);
        m.add_spring("hold_normal", "normal", "", 1e6, 10.0);
        Network net(m);
        const int n = net.num_states();
        REQUIRE(n == 10);  // gear, rack, carrier, normal, slider
        const double rb = s.base_radius;
        // delta = r_b theta - cos(a) (x_rack - x_carrier) + sin(a) y: 8 um into the drive
        // flanks (the half backlash 50 um, 20 um sin(a) of it closed by the step).
        const double theta = phi, delta = 0.5 * s.backlash + 8e-6;
        const double x_rack = (rb * theta - delta) / std::cos(s.pressure_angle);
        const std::vector<double> y = {theta, x_rack, 0.0, 0.0, 0.0, 2.0, 0.02, -0.01, 0.005, 0.0};
        check_jacobian(net, y, 0.0, 1e-10);  // sets the modes from y
        std::vector<double> f0(n);
        net.derivatives(0.0, y.data(), f0.data());
        CHECK(std::abs(f0[n / 2]) > 1.0);  // the gear is loaded
    }
}

TEST_CASE("geometric rack mesh: per-tooth centre distance and its validation") {
    Model m = rack_model();
    RackMeshSpec s = base_spec();
    s.geometric = true;
    s.centre_steps = {{2.5 * s.rack_pitch, 30e-6}};  // teeth 3, 4, ... further
    m.add_rack_mesh("mesh", "gear", s);
    const GearMesh& g = mesh_of(m, "mesh");
    CHECK(g.spec().geometric);
    CHECK(g.spec().offset.knots.empty());  // no offset: the teeth carry it
    const double sa = std::sin(s.pressure_angle), mid = 0.25;
    double w, dw, ddw;
    // Pair n meets rack tooth 3 - n: pairs 0, -1, ... on teeth 3, 4, ...
    g.pair_clearance(0, mid, &w, &dw, &ddw);
    CHECK(w == doctest::Approx(sa * 30e-6).epsilon(1e-12));
    g.pair_clearance(-4, mid, &w, &dw, &ddw);
    CHECK(w == doctest::Approx(sa * 30e-6).epsilon(1e-12));
    g.pair_clearance(1, mid, &w, &dw, &ddw);
    CHECK(w == 0.0);
    // A step closing the backlash is refused, naming it.
    Model m2 = rack_model();
    s.centre_steps = {{2.5 * s.rack_pitch, -0.6 * s.backlash / sa}};
    CHECK(message_has([&] { m2.add_rack_mesh("mesh", "gear", s); }, "closes the backlash"));
}
