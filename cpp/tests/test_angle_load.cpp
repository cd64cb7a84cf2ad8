// Crank-angle-synchronous loads: evaluation from the absolute angle, the Jacobian column
// of the reference DOF against finite differences of the right-hand side, validation.
#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "jacobian_check.hpp"
#include "network.hpp"

using namespace gearcore;

namespace {

// The message of the std::invalid_argument `f` throws ("" if it throws none).
std::string message_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "";
}

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

}  // namespace

TEST_CASE("angle load: evaluated at the absolute angle (nominal + deviation)") {
    // One free inertia with its own crank-angle load and a ramped nominal motion, and one
    // driven by a prescribed reference with a harmonic on its angle.
    const double J = 0.07, p0 = 0.4, w = 80.0, alpha = 30.0, mean = 1.5;
    const std::vector<EngineOrder> orders = {{1.0, 20.0, 0.3}, {0.5, 4.0, -1.1}};
    Model m;
    m.add_inertia("crank", 0.1);
    m.add_inertia("fly", J);
    m.add_inertia("probe", 2.0);
    m.prescribe("crank", 0.2, 50.0, {{100.0, 0.01, 0.7}});
    m.set_speed("fly", w, alpha, p0);
    m.add_angle_load("self", "fly", "fly", mean, orders);
    m.add_angle_load("driven", "probe", "crank", 0.0, {{3.0, 5.0, 0.0}});
    Network net(m);
    const double t = 0.37, d = 0.05, v = -0.3;
    const std::vector<double> y = {d, 0.0, v, 0.0};
    std::vector<double> ydot(4);
    REQUIRE(net.derivatives(t, y.data(), ydot.data()));
    const double theta = p0 + w * t + 0.5 * alpha * t * t + d;
    double torque = mean;
    for (const EngineOrder& o : orders) torque += o.amplitude * std::cos(o.order * theta + o.phase);
    // The state derivative is the deviation's: the nominal acceleration is taken off.
    CHECK(ydot[2] == doctest::Approx(torque / J - alpha).epsilon(1e-12));
    CHECK(ydot[0] == v);
    const double crank = 0.2 + 50.0 * t + 0.01 * std::cos(100.0 * t + 0.7);
    CHECK(ydot[3] == doctest::Approx(5.0 * std::cos(3.0 * crank) / 2.0).epsilon(1e-12));
}

TEST_CASE("angle load: Jacobian column of the reference against finite differences") {
    // Referenced to the loaded DOF itself, to another free DOF, and to a prescribed one
    // (no column: its angle is a function of time). Amplitudes are chosen so the loads'
    // slopes (A n / J up to ~600 1/s^2) are as large as the springs' k/J entries: a
    // missing or mis-signed load term fails the 1e-5 relative check by orders.
    Model m;
    m.add_inertia("crank", 0.1);
    m.add_inertia("fly", 0.07);
    m.add_inertia("input", 0.005);
    m.add_inertia("gear", 0.002);
    m.prescribe("crank", 0.0, 80.0, {});
    m.set_speed("fly", 80.0, 15.0, 0.3);
    m.set_speed("input", 80.0);
    m.set_speed("gear", 80.0);
    m.add_spring("clutch", "fly", "input", 11.0, 0.05);
    m.add_spring("shaft", "input", "gear", 3.0, 0.01);
    m.add_angle_load("engine", "fly", "fly", 0.8, {{1.0, 20.0, 0.4}, {2.0, 8.0, -0.9}});
    m.add_angle_load("ripple", "input", "fly", 0.0, {{0.5, 1.0, 0.2}});
    m.add_angle_load("driven", "gear", "crank", 0.1, {{2.0, 0.5, 0.0}});
    m.add_angle_load("self_gear", "gear", "gear", 0.0, {{1.5, 0.3, 1.0}});
    Network net(m);
    const int n = net.num_states();
    REQUIRE(n == 6);
    const std::vector<double> y = {0.02, -0.01, 0.03, 0.5, -0.4, 0.2};
    // Central differences at h = 1e-7: O(h^2) truncation (A n^2 h^2 / J ~ 1e-11) and
    // O(eps/h) rounding (~1e-7 of |ydot|) are far below 1e-5 of the column's largest entry.
    std::vector<double> jac(n * n);
    for (double t : {0.0, 0.0123, 0.71}) {
        check_jacobian(net, y, t, 1e-7, 1e-7);
        // The load terms are there: the fly column's entry in input's velocity row holds
        // the spring (+k/J_input) plus the ripple's slope / J_input.
        net.jacobian(t, y.data(), jac.data(), n);
        const double theta = 0.3 + 80.0 * t + 7.5 * t * t + y[0];
        const double ripple = -1.0 * 0.5 * std::sin(0.5 * theta + 0.2) / 0.005;
        CHECK(jac[0 * n + 3 + 1] == doctest::Approx(11.0 / 0.005 + ripple).epsilon(1e-12));
        const double engine =
            -(20.0 * std::sin(theta + 0.4) + 8.0 * 2.0 * std::sin(2.0 * theta - 0.9)) / 0.07;
        CHECK(jac[0 * n + 3 + 0] == doctest::Approx(-11.0 / 0.07 + engine).epsilon(1e-12));
    }
}

TEST_CASE("angle load: validation names the argument and value") {
    Model m;
    m.add_inertia("fly", 0.07);
    m.add_inertia("crank", 0.1);
    m.add_mass("slider", 1.0);
    m.prescribe("crank", 0.0, 80.0, {});
    m.add_spring("clutch", "fly", "", 10.0, 0.0);
    m.add_load("push", "slider", 1.0, {});
    const std::vector<EngineOrder> ok = {{1.0, 2.0, 0.0}};
    auto add = [&](const std::string& name, const std::string& dof, const std::string& ref,
                   double mean, const std::vector<EngineOrder>& orders) {
        return message_of([&] { m.add_angle_load(name, dof, ref, mean, orders); });
    };
    CHECK(contains(add("", "fly", "fly", 0.0, ok), "load name must not be empty"));
    CHECK(contains(add("fly", "fly", "fly", 0.0, ok), "name 'fly' is already used by a DOF"));
    CHECK(contains(add("clutch", "fly", "fly", 0.0, ok), "already used by element"));
    CHECK(contains(add("push", "fly", "fly", 0.0, ok), "name 'push' is already used by a load"));
    CHECK(contains(add("e", "nope", "fly", 0.0, ok), "unknown DOF 'nope'"));
    CHECK(contains(add("e", "fly", "nope", 0.0, ok), "unknown DOF 'nope'"));
    CHECK(contains(add("e", "crank", "fly", 0.0, ok), "DOF 'crank' is prescribed"));
    CHECK(contains(add("e", "fly", "slider", 0.0, ok), "reference 'slider' is translational"));
    CHECK(contains(add("e", "fly", "fly", std::nan(""), ok),
                   "add_angle_load 'e': mean must be finite, got nan"));
    CHECK(contains(add("e", "fly", "fly", 0.0, {{1.0, 2.0, 0.0}, {0.0, 1.0, 0.0}}),
                   "add_angle_load 'e', orders[1]: order must be a positive finite number, got 0"));
    CHECK(contains(add("e", "fly", "fly", 0.0, {{-2.0, 1.0, 0.0}}),
                   "order must be a positive finite number, got -2"));
    CHECK(contains(add("e", "fly", "fly", 0.0, {{INFINITY, 1.0, 0.0}}), "order must be"));
    CHECK(contains(add("e", "fly", "fly", 0.0, {{1.0, std::nan(""), 0.0}}),
                   "orders[0]: amplitude must be finite, got nan"));
    CHECK(contains(add("e", "fly", "fly", 0.0, {{1.0, 1.0, INFINITY}}),
                   "orders[0]: phase must be finite, got inf"));
    CHECK(m.loads().size() == 1);  // rejected loads leave no trace
    // Valid: referenced to a translational-loaded DOF's rotational crank, and to a
    // prescribed reference; a loaded DOF cannot be prescribed afterwards.
    CHECK(add("piston", "slider", "fly", 0.0, ok).empty());
    CHECK(add("driven", "fly", "crank", 0.0, ok).empty());
    CHECK(add("engine", "fly", "fly", 0.0, {}).empty());
    CHECK(m.loads().size() == 4);
    CHECK(m.loads()[3].reference == m.dof_index("fly"));
    CHECK(contains(message_of([&] { m.prescribe("fly", 0.0, 1.0, {}); }), "carries load 'driven'"));
}
