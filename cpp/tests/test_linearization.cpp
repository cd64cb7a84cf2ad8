// Linearization at rest against closed-form natural frequencies and rigid-body counts.
#include <doctest/doctest.h>

#include <cmath>

#include "gearcore/linearization.hpp"

using namespace gearcore;

TEST_CASE("two free inertias on a spring: one rigid mode, w = sqrt(k (J1+J2)/(J1 J2))") {
    Model m;
    m.add_inertia("a", 0.0707);
    m.add_inertia("b", 0.0047);
    m.add_spring("k", "a", "b", 11.459, 0.05);
    const LinearMatrices lin = linearize_at_rest(m);
    CHECK(lin.rigid_body_modes == 1);
    const Eigen::VectorXd w = natural_frequencies(m);
    REQUIRE(w.size() == 1);
    CHECK(w[0] == doctest::Approx(std::sqrt(11.459 * (0.0707 + 0.0047) / (0.0707 * 0.0047))));
}

TEST_CASE("a prescribed DOF grounds its neighbours: w = sqrt(k/J2)") {
    Model m;
    m.add_inertia("a", 0.0707);
    m.add_inertia("b", 0.0047);
    m.prescribe("a", 0.0, 80.0, {});
    m.add_spring("k", "a", "b", 11.459, 0.05);
    CHECK(linearize_at_rest(m).rigid_body_modes == 0);
    const Eigen::VectorXd w = natural_frequencies(m);
    REQUIRE(w.size() == 1);
    CHECK(w[0] == doctest::Approx(std::sqrt(11.459 / 0.0047)));
}

TEST_CASE("a gear ratio keeps the rigid mode; a drag does not connect") {
    Model m;
    m.add_inertia("a", 0.005);
    m.add_inertia("b", 0.0005);
    m.add_inertia("loose", 1.0);
    m.add_spring("mesh", "a", "b", 2e8, 200.0, 0.030, 0.045);
    m.add_drag("drag", "loose", "", 1e-4, 0.05, 0.5);
    const LinearMatrices lin = linearize_at_rest(m);
    CHECK(lin.rigid_body_modes == 2);  // the meshed pair and the isolated loose inertia
    const Eigen::VectorXd w = natural_frequencies(m);
    REQUIRE(w.size() == 1);
    const double je = 1.0 / (0.030 * 0.030 / 0.005 + 0.045 * 0.045 / 0.0005);
    CHECK(w[0] == doctest::Approx(std::sqrt(2e8 / je)));
}

TEST_CASE("an inconsistent loop of ratios locks the rigid motion") {
    Model m;
    m.add_inertia("a", 1.0);
    m.add_inertia("b", 1.0);
    m.add_spring("k1", "a", "b", 100.0, 0.0, 1.0, 1.0);
    m.add_spring("k2", "a", "b", 100.0, 0.0, 1.0, 2.0);
    CHECK(linearize_at_rest(m).rigid_body_modes == 0);
    CHECK(natural_frequencies(m).size() == 2);
}
