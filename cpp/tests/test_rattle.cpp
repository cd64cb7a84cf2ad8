// The shared rattle arithmetic and the drag torque at the nominal speeds.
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
