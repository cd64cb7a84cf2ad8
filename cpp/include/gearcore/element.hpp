// The element interface: a constitutive law acting on a linear combination of DOFs.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace gearcore {

// One DOF of an element's deflection delta = sum(coef * q[dof]).
struct Term {
    int dof = -1;
    double coef = 1.0;
};

// What a law reads. delta and rate are absolute (nominal motion included).
// mode is the element's discrete state (contact side, clutch stage), owned by the
// solver so an Element stays immutable and shareable between threads.
// phase and phase_rate: the absolute position (nominal motion + deviation) and velocity
// of the element's phase DOF (Element::phase_dof(), a gear mesh's pinion), filled by
// the network only for elements that declare one; 0 otherwise. A law that depends on
// an angle reads it here rather than from t, so it follows the simulated motion.
struct LawInput {
    double t = 0.0;
    double delta = 0.0;
    double rate = 0.0;
    int mode = 0;
    double phase = 0.0;
    double phase_rate = 0.0;
};

// The law's force f and its partial derivatives; generalized force on DOF i is -coef_i*f.
// d_phase, d_phase_rate: df/dphase and df/dphase_rate at fixed delta and rate (zero
// for laws without a phase DOF); the network adds them to the phase DOF's columns.
struct LawOutput {
    double force = 0.0;
    double d_delta = 0.0;
    double d_rate = 0.0;
    double d_phase = 0.0;
    double d_phase_rate = 0.0;
    // A further generalized force on the phase DOF, beyond -coef * force: the lever arm
    // a law of geometry gives the phase DOF when its contact point leaves the line the
    // terms describe (a tooth corner off the line of action). Its partials in the same
    // four inputs. Zero for every law that is a force along delta.
    double phase_force = 0.0;
    double phase_force_d_delta = 0.0;
    double phase_force_d_rate = 0.0;
    double phase_force_d_phase = 0.0;
    double phase_force_d_phase_rate = 0.0;
};

class Element {
public:
    Element(std::string name, std::vector<Term> terms);
    virtual ~Element() = default;

    virtual std::unique_ptr<Element> clone() const = 0;
    // Short kind name used in messages and introspection ("spring", "drag", ...).
    virtual const char* kind() const = 0;
    virtual LawOutput evaluate(const LawInput& in) const = 0;

    // Stiffness df/ddelta of the linearization at rest (delta = rate = 0, contacts closed).
    virtual double rest_stiffness() const;
    // Viscous coefficient df/drate of the same linearization.
    virtual double rest_damping() const;

    // Characteristic deflection of the law (a clearance's backlash), 0 if it has none;
    // sets the default absolute tolerance of the DOFs it acts on.
    virtual double deflection_scale() const { return 0.0; }

    // Switching surfaces (events). An element with none keeps mode 0 throughout.
    virtual int num_surfaces() const { return 0; }
    virtual void surfaces(const LawInput& /*in*/, double* /*g*/) const {}
    // Mode implied by the state; `crossing` gives, per surface, the direction CVODE
    // reported (+1 rising, -1 falling, 0 not crossed), which decides ties at g == 0.
    virtual int mode_for(const LawInput& in, const int* crossing) const;

    // First and second time derivatives of every surface along the motion, from the
    // input's delta, rate, phase and phase_rate and the accelerations delta'' and
    // phase'' (the mode held fixed). The solver reads them where a surface is exactly
    // zero without a crossing reported (at t0 and after a re-initialization): CVODE
    // deactivates such a root and never reports the state leaving it, so the mode must
    // already be the side the state departs to, the sign of the first non-zero
    // derivative. Elements with surfaces override it; the default writes zeros.
    virtual void surface_rates(const LawInput& in, double accel, double phase_accel, double* dg,
                               double* d2g) const;

    // A lower bound on the time before the deflection can reach one of the element's
    // switching surfaces, from the current delta, rate and acceleration `accel`
    // (delta''); the solver lets its steps grow up to half of it. 0: no bound known (in
    // contact, say), keep the fixed step cap; infinity: no surfaces.
    virtual double time_to_surface(const LawInput& in, double accel) const;

    // The DOF whose absolute position and velocity the law reads as LawInput::phase and
    // phase_rate (a gear mesh's pinion: the mesh phase follows its simulated angle);
    // -1 for none.
    virtual int phase_dof() const { return -1; }
    // The mode as reported in Solution::mode and in the event list (a signed char): an
    // element whose internal mode packs more states than that (a gear mesh: the phase
    // interval and every tooth pair's flank) reports a summary, e.g. the contact side.
    virtual int reported_mode(const LawInput& in) const { return in.mode; }

    // Exact Coulomb friction (FrictionLaw::stick_slip, gearcore/stick_slip.hpp): the
    // friction limit T_f >= 0 in mode in.mode, for an element whose friction is exact;
    // negative (the default) for every other. The network then owns the element's slip
    // state (the packed mode's slip part) and its friction surfaces: evaluate() applies
    // +-T_f while sliding and no friction while stuck, where the network adds the
    // constraint force. The element's own surfaces and mode_for keep the slip part.
    virtual double friction_limit(const LawInput& /*in*/) const { return -1.0; }

    const std::string& name() const { return name_; }
    const std::vector<Term>& terms() const { return terms_; }

private:
    std::string name_;
    std::vector<Term> terms_;
};

using ElementPtr = std::unique_ptr<Element>;

// Time to cover `distance` (>= 0) from speed |rate| under an acceleration bounded by
// twice |accel|: 2d / (|v| + sqrt(v^2 + 4|a|d)). Infinity when nothing moves.
double time_to_cover(double distance, double rate, double accel);

}  // namespace gearcore
