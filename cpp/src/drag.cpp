#include "gearcore/elements/drag.hpp"

#include <cmath>
#include <utility>

#include "validate.hpp"

namespace gearcore {

Drag::Drag(std::string name, std::vector<Term> terms, double viscous, double coulomb,
           double coulomb_speed)
    : Element(std::move(name), std::move(terms)), viscous_(viscous), coulomb_(coulomb),
      coulomb_speed_(coulomb_speed) {
    const std::string where = "drag '" + this->name() + "'";
    require_non_negative(viscous, "viscous", where);
    require_non_negative(coulomb, "coulomb", where);
    require_positive(coulomb_speed, "coulomb_speed", where);
}

std::unique_ptr<Element> Drag::clone() const { return std::make_unique<Drag>(*this); }

LawOutput Drag::evaluate(const LawInput& in) const {
    const double th = std::tanh(in.rate / coulomb_speed_);
    const double force = viscous_ * in.rate + coulomb_ * th;
    const double d_rate = viscous_ + coulomb_ * (1.0 - th * th) / coulomb_speed_;
    return {force, 0.0, d_rate};
}

}  // namespace gearcore
