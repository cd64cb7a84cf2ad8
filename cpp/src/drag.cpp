#include "gearcore/elements/drag.hpp"

#include <cmath>
#include <utility>

#include "validate.hpp"

namespace gearcore {

Drag::Drag(std::string name, std::vector<Term> terms, double viscous, double coulomb,
           double coulomb_speed, FrictionLaw friction_law)
    : Element(std::move(name), std::move(terms)), viscous_(viscous), coulomb_(coulomb),
      coulomb_speed_(coulomb_speed), friction_law_(friction_law) {
    const std::string where = "drag '" + this->name() + "'";
    require_non_negative(viscous, "viscous", where);
    require_non_negative(coulomb, "coulomb", where);
    require_positive(coulomb_speed, "coulomb_speed", where);
}

std::unique_ptr<Element> Drag::clone() const { return std::make_unique<Drag>(*this); }

LawOutput Drag::evaluate(const LawInput& in) const {
    if (friction_law_ == FrictionLaw::stick_slip) {
        // The mode is the slip state; stuck (0), the network supplies the friction.
        return {viscous_ * in.rate + coulomb_ * friction_slip(in.mode), 0.0, viscous_};
    }
    const double th = std::tanh(in.rate / coulomb_speed_);
    const double force = viscous_ * in.rate + coulomb_ * th;
    const double d_rate = viscous_ + coulomb_ * (1.0 - th * th) / coulomb_speed_;
    return {force, 0.0, d_rate};
}

double Drag::friction_limit(const LawInput& /*in*/) const {
    return friction_law_ == FrictionLaw::stick_slip ? coulomb_ : -1.0;
}

}  // namespace gearcore
