// The lumped-parameter network: DOFs, elements acting on combinations of DOFs, loads.
// Everything in SI units (rad, m, kg m^2, kg, N m, N).
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "gearcore/element.hpp"
#include "gearcore/elements/clutch_damper.hpp"
#include "gearcore/elements/gear_mesh.hpp"
#include "gearcore/elements/rack_mesh.hpp"
#include "gearcore/motion.hpp"

namespace gearcore {

enum class DofKind { rotational, translational };

struct Dof {
    std::string name;
    DofKind kind = DofKind::rotational;
    double inertia = 1.0;  // kg m^2 (rotational) or kg (translational)
    bool prescribed = false;
    // Nominal motion; for a prescribed DOF its motion is nominal + harmonics.
    NominalMotion nominal;
    std::vector<Harmonic> harmonics;  // prescribed DOFs only
    // Absolute initial state; unset means "on the nominal motion".
    std::optional<double> initial_position;
    std::optional<double> initial_velocity;
};

// One engine order of an angle-synchronous load: amplitude*cos(order*theta + phase).
// order in cycles per revolution of the reference (> 0; half orders are a four-stroke
// engine's), amplitude in N m or N, phase in rad.
struct EngineOrder {
    double order = 1.0;
    double amplitude = 0.0;
    double phase = 0.0;
};

// Value and slope d/dtheta of sum A_n cos(n theta + phase_n).
struct OrderValue {
    double value = 0.0;
    double slope = 0.0;
};

inline OrderValue evaluate_orders(const std::vector<EngineOrder>& orders, double theta) {
    OrderValue out;
    for (const EngineOrder& o : orders) {
        const double arg = o.order * theta + o.phase;
        out.value += o.amplitude * std::cos(arg);
        out.slope -= o.amplitude * o.order * std::sin(arg);
    }
    return out;
}

inline double orders_value(const std::vector<EngineOrder>& orders, double theta) {
    double v = 0.0;
    for (const EngineOrder& o : orders) v += o.amplitude * std::cos(o.order * theta + o.phase);
    return v;
}

// A torque (force) on `dof`: mean + sum of harmonics in time t, plus, when reference >= 0,
// sum of engine orders in theta_ref, the absolute angle (nominal motion + deviation) of
// DOF `reference`. add_load fills the harmonics, add_angle_load the reference and orders.
struct Load {
    std::string name;
    int dof = -1;
    double mean = 0.0;  // N m or N
    std::vector<Harmonic> harmonics;
    int reference = -1;  // -1: the load is a function of time only
    std::vector<EngineOrder> orders;
};

// The engine's model. Every add_* validates its arguments and throws
// std::invalid_argument naming the argument and its value.
class Model {
public:
    Model() = default;
    Model(const Model& other);
    Model& operator=(const Model& other);
    Model(Model&&) noexcept = default;
    Model& operator=(Model&&) noexcept = default;

    int add_inertia(const std::string& name, double inertia);
    int add_mass(const std::string& name, double mass);

    // Impose q(t) = position + speed*t + sum A cos(omega t + phase).
    void prescribe(const std::string& dof, double position, double speed,
                   const std::vector<Harmonic>& harmonics);
    // Nominal motion of a free DOF: position + speed*t + acceleration*t^2/2.
    void set_speed(const std::string& dof, double speed, double acceleration = 0.0,
                   double position = 0.0);
    // Absolute initial position/velocity at the start time; unset keeps the nominal value.
    void set_initial(const std::string& dof, std::optional<double> position,
                     std::optional<double> velocity);

    // b empty: the element acts between a and ground. delta = arm_a*q_a - arm_b*q_b.
    void add_spring(const std::string& name, const std::string& a, const std::string& b,
                    double stiffness, double damping, double arm_a = 1.0, double arm_b = 1.0);
    // friction_law: the Coulomb part's, tanh (coulomb_speed its regularization speed) or
    // exact stick_slip (see gearcore/stick_slip.hpp).
    void add_drag(const std::string& name, const std::string& a, const std::string& b,
                  double viscous, double coulomb, double coulomb_speed, double arm_a = 1.0,
                  double arm_b = 1.0, FrictionLaw friction_law = FrictionLaw::tanh);
    // Backlash: total free play `backlash` in units of delta = arm_a*q_a - arm_b*q_b,
    // with the contact law `law` (see elements/clearance.hpp).
    void add_clearance(const std::string& name, const std::string& a, const std::string& b,
                       double stiffness, double backlash, double damping, double arm_a,
                       double arm_b, ContactLaw law = ContactLaw::elastobacklash);
    // Multi-stage clutch damper on delta = arm_a*q_a - arm_b*q_b (see elements/clutch_damper.hpp):
    // drive stages for delta > 0, coast stages for delta < 0 (empty: mirror of drive),
    // end stop stiffness N m/rad, friction_speed rad/s (the tanh regularization speed),
    // friction_law tanh or exact stick_slip (see gearcore/stick_slip.hpp).
    void add_clutch_damper(const std::string& name, const std::string& a, const std::string& b,
                           const std::vector<ClutchStage>& drive,
                           const std::vector<ClutchStage>& coast, double end_stop_stiffness,
                           double friction_speed, double arm_a = 1.0, double arm_b = 1.0,
                           FrictionLaw friction_law = FrictionLaw::tanh);
    // Gear mesh between the rotational DOFs `pinion` and `gear` (see elements/gear_mesh.hpp):
    // delta = r_b1 theta_p - r_b2 theta_g + y_p - y_g, with y_p, y_g the translational
    // DOFs lateral_pinion, lateral_gear (empty: none) displaced along the drive line of
    // action, in the direction of the force the pinion exerts on the gear. The mesh phase
    // follows the pinion's simulated angle.
    void add_gear_mesh(const std::string& name, const std::string& pinion, const std::string& gear,
                       GearMeshSpec spec, const std::string& lateral_pinion = "",
                       const std::string& lateral_gear = "");
    // Rack mesh of the rotational DOF `gear` with a straight rack (see elements/rack_mesh.hpp):
    // spec.rack, spec.carrier, spec.normal name translational DOFs (empty: none), distinct
    // from `gear` and each other, as are spec.extra_terms' DOFs.
    void add_rack_mesh(const std::string& name, const std::string& gear, const RackMeshSpec& spec);
    // An element built elsewhere (its terms must reference this model's DOFs).
    void add_element(ElementPtr element);
    void add_load(const std::string& name, const std::string& dof, double mean,
                  const std::vector<Harmonic>& harmonics);
    // Crank-angle-synchronous load on `dof`: mean + sum A_n cos(n*theta_ref + phase_n) with
    // theta_ref the absolute angle of the rotational DOF `reference` (may be `dof` itself,
    // another free DOF or a prescribed one). Its slope in theta_ref enters the solver's
    // Jacobian; the linearization at rest leaves it out (its average over a revolution
    // is zero for every order: a periodic, parametric stiffness, not a constant one).
    void add_angle_load(const std::string& name, const std::string& dof,
                        const std::string& reference, double mean,
                        const std::vector<EngineOrder>& orders);

    int dof_index(const std::string& name) const;  // throws for an unknown name
    int element_index(const std::string& name) const;
    const std::vector<Dof>& dofs() const { return dofs_; }
    const std::vector<ElementPtr>& elements() const { return elements_; }
    const std::vector<Load>& loads() const { return loads_; }
    int num_free() const;

    // Throws std::invalid_argument when the model cannot be simulated (no free DOF).
    void check_complete() const;

private:
    int add_dof(const std::string& name, DofKind kind, double inertia, const char* what);
    std::vector<Term> two_point_terms(const std::string& element, const std::string& a,
                                      const std::string& b, double arm_a, double arm_b) const;
    void check_new_name(const std::string& name, const char* what) const;

    std::vector<Dof> dofs_;
    std::vector<ElementPtr> elements_;
    std::vector<Load> loads_;
};

// The angular frequencies (rad/s, > 0) of everything that forces `model` periodically on
// its nominal motion: load and prescribed harmonics, engine orders times their reference
// DOF's nominal speed, and each gear mesh's tooth frequency z_p * Omega_p (with the pinion's
// and the gear's rotation rates when their teeth carry errors or defects). A periodic
// orbit's period must be a whole number of cycles of each. Aperiodic forcing (a rack's
// errors along its length, a nominal acceleration) is not listed.
std::vector<double> forcing_frequencies(const Model& model);

// The solver's state layout (deviation coordinates): the free DOFs' positions in model
// order, then their velocities, each the absolute value minus the DOF's nominal motion.

// The deviation state at t0 from the model's initial conditions: each set initial
// position (velocity) minus the nominal motion's at t0, 0 where none is set.
std::vector<double> initial_deviation_state(const Model& model, double t0);

// Absolute positions and velocities of the free DOFs at time t in the state layout
// (size 2 * num_free), turned in place into deviations: the nominal motion at t, as the
// solver adds it back to its output, subtracted.
void subtract_nominal_motion(const Model& model, double t, double* state);

}  // namespace gearcore
