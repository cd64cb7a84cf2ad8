// The shared rattle arithmetic and the drag torque and power at the nominal speeds.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "gearcore/rattle.hpp"

using namespace gearcore;

TEST_CASE("rattle level, index and gain: closed forms") {
    // A sinusoidal beta of amplitude 1 (rms 1/sqrt 2) is the 0 dB threshold.
    CHECK(rattle_level(1.0 / std::sqrt(2.0)) == doctest::Approx(0.0).scale(1.0).epsilon(1e-15));
    CHECK(rattle_level(10.0 / std::sqrt(2.0)) == doctest::Approx(20.0).epsilon(1e-15));
    CHECK(rattle_level(0.0) == -std::numeric_limits<double>::infinity());
    CHECK(std::isnan(rattle_level(std::nan(""))));
    CHECK(rattle_index(3.0, 2.0) == 1.5);
    CHECK(std::isnan(rattle_index(3.0, 0.0)));
    CHECK(rattle_gain(5e-4, 0.03, 0.05, 0.045) == doctest::Approx(5e-4 * 0.03 / (0.05 * 0.045)));
}

TEST_CASE("nominal drag torque: viscous + tanh Coulomb at the nominal relative speed") {
    Model m;
    m.add_inertia("shaft", 1.0);
    m.add_inertia("gear", 1e-3);
    m.set_speed("shaft", 100.0);
    m.set_speed("gear", 60.0);
    m.add_drag("to_ground", "gear", "", 1e-4, 0.05, 0.5);
    m.add_drag("relative", "gear", "shaft", 2e-4, 0.0, 1.0, 2.0, 1.0);  // delta' = 2*60 - 100
    const double expected = 1e-4 * 60.0 + 0.05 * std::tanh(60.0 / 0.5) + 2.0 * (2e-4 * 20.0);
    CHECK(nominal_drag_torque(m, m.dof_index("gear")) == doctest::Approx(expected).epsilon(1e-15));
    // The shaft sees the relative drag's reaction: |-1 * f|.
    CHECK(nominal_drag_torque(m, m.dof_index("shaft")) == doctest::Approx(2e-4 * 20.0));
    m.add_inertia("idler", 1e-3);
    CHECK_THROWS_WITH_AS(nominal_drag_torque(m, m.dof_index("idler")),
                         doctest::Contains("no drag element acts on 'idler'"),
                         std::invalid_argument);
}

TEST_CASE("nominal drag power: the sum of f(v) v over the drag elements at nominal speeds") {
    Model m;
    m.add_inertia("shaft", 1.0);
    m.add_inertia("gear", 1e-3);
    m.set_speed("shaft", 100.0);
    m.set_speed("gear", 60.0);
    CHECK(nominal_drag_power(m) == 0.0);                      // no drag element
    m.add_spring("shaft_spring", "shaft", "gear", 1e3, 0.0);  // not a drag: no power
    m.add_drag("to_ground", "gear", "", 1e-4, 0.05, 0.5);
    m.add_drag("relative", "gear", "shaft", 2e-4, 0.0, 1.0, 2.0, 1.0);  // delta' = 2*60 - 100
    const double f_ground = 1e-4 * 60.0 + 0.05 * std::tanh(60.0 / 0.5);
    const double f_relative = 2e-4 * 20.0;
    CHECK(nominal_drag_power(m) == f_ground * 60.0 + f_relative * 20.0);
    // A DOF at rest dissipates nothing.
    Model still;
    still.add_inertia("gear", 1e-3);
    still.add_drag("to_ground", "gear", "", 1e-4, 0.05, 0.5);
    CHECK(nominal_drag_power(still) == 0.0);
}

TEST_CASE("contact summary: impacts above the threshold, free time exact between events") {
    // Element 1 free from 0 to 0.2, in contact to 0.5 (impact at 2 m/s), free to 0.7, a
    // slow touch (1e-4 m/s, not an impact) to 0.9; element 0's events are ignored.
    const double t[] = {0.1, 0.2, 0.5, 0.7, 0.9};
    const int element[] = {0, 1, 1, 1, 1};
    const int to_mode[] = {1, 1, 0, -1, 0};
    const double rate[] = {5.0, 2.0, -1.0, -1e-4, 0.5};
    const ContactSummary c = contact_summary(t, element, to_mode, rate, 5, 1, 0, 0.0, 1.0, 1e-3);
    CHECK(c.impacts == 1);
    CHECK(c.free_time == doctest::Approx(0.2 + 0.2 + 0.1));
    CHECK(c.span == 1.0);
    // The sums run over the counted impact alone (2 m/s), not the slow touch.
    CHECK(c.approach_speed_sum == 2.0);
    CHECK(c.approach_speed_square_sum == 4.0);
    // Inside a window that starts in contact: only what follows counts.
    const ContactSummary d = contact_summary(t, element, to_mode, rate, 5, 1, 1, 0.3, 0.8, 1e-3);
    CHECK(d.impacts == 0);
    CHECK(d.free_time == doctest::Approx(0.2));
}

TEST_CASE("contact effective mass: 1 / sum of arm^2 / inertia over the free DOFs") {
    Model m;
    m.add_inertia("input", 4.7e-3);
    m.add_inertia("loose", 5e-4);
    m.add_clearance("mesh", "input", "loose", 2e8, 3e-4, 200.0, 0.03, 0.045);
    const double expected = 1.0 / (0.03 * 0.03 / 4.7e-3 + 0.045 * 0.045 / 5e-4);
    CHECK(contact_effective_mass(m, m.element_index("mesh")) ==
          doctest::Approx(expected).epsilon(1e-15));
    // A prescribed DOF is infinitely heavy: only the loose gear's term is left.
    Model p;
    p.add_inertia("input", 4.7e-3);
    p.add_inertia("loose", 5e-4);
    p.prescribe("input", 0.0, 80.0, {});
    p.add_clearance("mesh", "input", "loose", 2e8, 3e-4, 200.0, 0.03, 0.045);
    CHECK(contact_effective_mass(p, p.element_index("mesh")) ==
          doctest::Approx(5e-4 / (0.045 * 0.045)).epsilon(1e-15));
    Model g;  // a clearance to ground on a prescribed DOF stops nothing finite
    g.add_inertia("shaft", 1.0);
    g.prescribe("shaft", 0.0, 1.0, {});
    g.add_clearance("stop", "shaft", "", 1e6, 1e-3, 0.0, 1.0, 1.0);
    CHECK(std::isinf(contact_effective_mass(g, g.element_index("stop"))));
    CHECK_THROWS_AS(contact_effective_mass(g, 5), std::out_of_range);
}
