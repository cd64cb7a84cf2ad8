// Drag: f = c_v*delta' + T_c*tanh(delta'/v_c). Churning and bearing losses of a loose gear.
//
// With FrictionLaw::stick_slip the Coulomb part is exact (gearcore/stick_slip.hpp):
// f = c_v*delta' + T_c*slip while sliding, c_v*delta' plus the network's constraint force
// while stuck; the mode is the slip state (-1, 0 stuck, +1) and v_c is unused.
#pragma once

#include "gearcore/element.hpp"
#include "gearcore/stick_slip.hpp"

namespace gearcore {

class Drag final : public Element {
public:
    // viscous in N m s/rad (or N s/m), coulomb in N m (or N), coulomb_speed in rad/s (or m/s):
    // the speed over which the Coulomb part is regularized by tanh.
    Drag(std::string name, std::vector<Term> terms, double viscous, double coulomb,
         double coulomb_speed, FrictionLaw friction_law = FrictionLaw::tanh);

    std::unique_ptr<Element> clone() const override;
    const char* kind() const override { return "drag"; }
    LawOutput evaluate(const LawInput& in) const override;
    double friction_limit(const LawInput& in) const override;

    double viscous() const { return viscous_; }
    double coulomb() const { return coulomb_; }
    double coulomb_speed() const { return coulomb_speed_; }
    FrictionLaw friction_law() const { return friction_law_; }

private:
    double viscous_;
    double coulomb_;
    double coulomb_speed_;
    FrictionLaw friction_law_;
};

}  // namespace gearcore
