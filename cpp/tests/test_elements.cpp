// Every element's analytic derivatives against central finite differences, and the
// assembled network Jacobian against finite differences of the right-hand side.
#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "gearcore/elements/clearance.hpp"
#include "gearcore/elements/drag.hpp"
#include "gearcore/elements/spring_damper.hpp"
#include "gearcore/model.hpp"
#include "network.hpp"

using namespace gearcore;

namespace {

// Central difference with step h relative to the point; truncation O(h^2).
void check_law(const Element& e, const LawInput& at) {
    const LawOutput out = e.evaluate(at);
    const double hd = 1e-6 * std::max(1.0, std::abs(at.delta));
    const double hr = 1e-6 * std::max(1.0, std::abs(at.rate));
    LawInput p = at, m = at;
    p.delta += hd;
    m.delta -= hd;
    const double fd_delta = (e.evaluate(p).force - e.evaluate(m).force) / (2 * hd);
    p = at;
    m = at;
    p.rate += hr;
    m.rate -= hr;
    const double fd_rate = (e.evaluate(p).force - e.evaluate(m).force) / (2 * hr);
    const double scale = std::abs(out.d_delta) + std::abs(out.d_rate) + 1.0;
    CHECK(out.d_delta == doctest::Approx(fd_delta).epsilon(1e-6).scale(scale));
    CHECK(out.d_rate == doctest::Approx(fd_rate).epsilon(1e-6).scale(scale));
}

}  // namespace

TEST_CASE("spring-damper law and derivatives") {
    SpringDamper s("s", {{0, 1.0}}, 1200.0, 3.5);
    const LawOutput out = s.evaluate({0.0, 0.01, -2.0, 0});
    CHECK(out.force == doctest::Approx(1200.0 * 0.01 + 3.5 * -2.0));
    for (double d : {-1.0, 0.0, 1e-3, 2.0})
        for (double r : {-5.0, 0.0, 0.3}) check_law(s, {0.0, d, r, 0});
}

TEST_CASE("drag law: viscous + tanh-regularized Coulomb, derivatives") {
    Drag d("d", {{0, 1.0}}, 1e-4, 0.05, 0.5);
    CHECK(d.evaluate({0.0, 0.0, 0.0, 0}).force == 0.0);
    CHECK(d.evaluate({0.0, 0.0, 100.0, 0}).force == doctest::Approx(1e-4 * 100.0 + 0.05));
    CHECK(d.evaluate({0.0, 0.0, -100.0, 0}).force == doctest::Approx(-1e-4 * 100.0 - 0.05));
    for (double r : {-3.0, -0.5, -0.01, 0.0, 0.2, 0.5, 4.0}) check_law(d, {0.0, 0.0, r, 0});
}

TEST_CASE("invalid element parameters throw") {
    CHECK_THROWS_AS(SpringDamper("s", {{0, 1.0}}, -1.0, 0.0), std::invalid_argument);
    CHECK_THROWS_AS(SpringDamper("s", {{0, 1.0}}, 1.0, std::nan("")), std::invalid_argument);
    CHECK_THROWS_AS(Drag("d", {{0, 1.0}}, 0.0, 1.0, 0.0), std::invalid_argument);
}

TEST_CASE("Model::add_clearance takes the contact law as an enum") {
    gearcore::Model m;
    m.add_mass("x", 1.0);
    m.add_clearance("a", "x", "", 1e4, 1e-3, 10.0, 1.0, 1.0);
    m.add_clearance("b", "x", "", 1e4, 1e-3, 10.0, 1.0, 1.0, gearcore::ContactLaw::kelvin_voigt);
    auto law = [&](const char* name) {
        return dynamic_cast<const gearcore::Clearance&>(*m.elements()[m.element_index(name)]).law();
    };
    CHECK(law("a") == gearcore::ContactLaw::elastobacklash);  // the default
    CHECK(law("b") == gearcore::ContactLaw::kelvin_voigt);
}

TEST_CASE("network Jacobian matches finite differences of the right-hand side") {
    Model m;
    m.add_inertia("drive", 0.07);
    m.add_inertia("a", 0.005);
    m.add_inertia("b", 0.0008);
    m.add_mass("c", 2.0);
    m.prescribe("drive", 0.0, 80.0, {{160.0, 0.01, 0.3}});
    m.set_speed("a", 80.0);
    m.set_speed("b", 80.0 * 0.03 / 0.045);
    m.add_spring("clutch", "drive", "a", 11.0, 0.05);
    m.add_spring("mesh", "a", "b", 2e5, 20.0, 0.03, 0.045);
    m.add_drag("drag", "b", "", 1e-4, 0.05, 0.5);
    m.add_spring("lat", "c", "", 1e5, 10.0);
    m.add_drag("rel", "c", "b", 0.2, 0.3, 0.1, 1.0, 0.02);
    Network net(m);
    const int n = net.num_states();
    std::vector<double> y = {1e-3, -2e-3, 5e-5, 0.3, -0.2, 0.01};
    REQUIRE(static_cast<int>(y.size()) == n);
    const double t = 0.0123;
    std::vector<double> jac(n * n), f_plus(n), f_minus(n);
    net.jacobian(t, y.data(), jac.data(), n);
    for (int j = 0; j < n; ++j) {
        const double h = 1e-7 * std::max(1.0, std::abs(y[j]));
        std::vector<double> yp = y, ym = y;
        yp[j] += h;
        ym[j] -= h;
        net.derivatives(t, yp.data(), f_plus.data());
        net.derivatives(t, ym.data(), f_minus.data());
        for (int i = 0; i < n; ++i) {
            const double fd = (f_plus[i] - f_minus[i]) / (2 * h);
            // Relative 1e-5 of the column's largest entry: central differences at h=1e-7
            // carry O(h^2) truncation and O(eps/h) rounding, both far below this.
            double col = 1.0;
            for (int r = 0; r < n; ++r) col = std::max(col, std::abs(jac[j * n + r]));
            CHECK(jac[j * n + i] == doctest::Approx(fd).epsilon(1e-5).scale(col));
        }
    }
}

TEST_CASE("nominal motion: a consistent mesh contributes exactly zero deflection") {
    Model m;
    m.add_inertia("a", 0.005);
    m.add_inertia("b", 0.0008);
    const double w = 83.7758;
    m.set_speed("a", w);
    m.set_speed("b", w * 0.030 / 0.045);
    m.add_spring("mesh", "a", "b", 2e8, 0.0, 0.030, 0.045);
    Network net(m);
    std::vector<double> y(4, 0.0), ydot(4, 1.0);
    for (double t : {0.0, 1.0, 1e4}) {
        net.derivatives(t, y.data(), ydot.data());
        for (double v : ydot) CHECK(v == 0.0);
    }
}

TEST_CASE("clearance laws: derivatives in every mode, never pulling, events") {
    for (ContactLaw law : {ContactLaw::elastobacklash, ContactLaw::kelvin_voigt}) {
        Clearance c("g", {{0, 1.0}}, 2e8, 1e-4, 200.0, law);
        // Points away from the kinks (clamp, min switch), in each mode.
        for (int mode : {-1, 0, 1}) {
            for (double p : {2e-6, 1e-5}) {
                for (double r : {-0.5, 0.05, 3.0}) {
                    const double delta = mode >= 0 ? 5e-5 + p : -5e-5 - p;
                    const LawInput in{0.0, delta, mode >= 0 ? r : -r, mode};
                    const double fc = 2e8 * p, fd = 200.0 * std::abs(in.rate);
                    if (std::abs(fc - fd) < 1e-3 * fc || std::abs(fc + fd) < 1e-3 * fc) continue;
                    check_law(c, in);
                    const double f = c.evaluate(in).force;
                    if (mode > 0) CHECK(f >= 0.0);
                    if (mode < 0) CHECK(f <= 0.0);
                    if (mode == 0) CHECK(f == 0.0);
                }
            }
        }
        // Continued across its surface while separating, the contact law is the free law
        // (zero); ElastoBacklash is zero there while approaching too. (Kelvin-Voigt's
        // continuation max(0, k p + c p') is not: its onset jump is real.)
        CHECK(c.evaluate({0.0, 4e-5, -10.0, 1}).force == 0.0);
        CHECK(c.evaluate({0.0, -4e-5, 10.0, -1}).force == 0.0);
        if (law == ContactLaw::elastobacklash) {
            CHECK(c.evaluate({0.0, 4e-5, 10.0, 1}).force == 0.0);
            CHECK(c.evaluate({0.0, -4e-5, -10.0, -1}).force == 0.0);
        }
        double g[2];
        c.surfaces({0.0, 0.0, 0.0, 0}, g);
        CHECK(g[0] == doctest::Approx(-5e-5));
        CHECK(g[1] == doctest::Approx(5e-5));
        const int none[2] = {0, 0}, rising_pos[2] = {1, 0}, falling_pos[2] = {-1, 0},
                  falling_neg[2] = {0, -1}, rising_neg[2] = {0, 1};
        CHECK(c.mode_for({0.0, 5e-5, 1.0, 0}, rising_pos) == 1);
        CHECK(c.mode_for({0.0, 5e-5, -1.0, 1}, falling_pos) == 0);
        CHECK(c.mode_for({0.0, -5e-5, -1.0, 0}, falling_neg) == -1);
        CHECK(c.mode_for({0.0, -5e-5, 1.0, -1}, rising_neg) == 0);
        CHECK(c.mode_for({0.0, 1e-3, 0.0, 0}, none) == 1);
        CHECK(c.mode_for({0.0, -1e-3, 0.0, 0}, none) == -1);
        CHECK(c.mode_for({0.0, 0.0, 0.0, 1}, none) == 0);
    }
}

TEST_CASE("elastobacklash: 2k p while damping exceeds the spring, k p + c p' after") {
    Clearance c("g", {{0, 1.0}}, 1000.0, 0.0, 10.0, ContactLaw::elastobacklash);
    CHECK(c.evaluate({0.0, 1e-3, 1.0, 1}).force == doctest::Approx(2.0));         // fd=10 > fc=1
    CHECK(c.evaluate({0.0, 1e-2, 0.5, 1}).force == doctest::Approx(10.0 + 5.0));  // fd=5 < fc=10
    CHECK(c.evaluate({0.0, 1e-2, -2.0, 1}).force == 0.0);                         // fc+fd < 0
    Clearance kv("g", {{0, 1.0}}, 1000.0, 0.0, 10.0, ContactLaw::kelvin_voigt);
    CHECK(kv.evaluate({0.0, 1e-3, 1.0, 1}).force == doctest::Approx(11.0));
}
