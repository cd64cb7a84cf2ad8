#include "gearcore/elements/spring_damper.hpp"

#include <utility>

#include "validate.hpp"

namespace gearcore {

SpringDamper::SpringDamper(std::string name, std::vector<Term> terms, double stiffness,
                           double damping)
    : Element(std::move(name), std::move(terms)), stiffness_(stiffness), damping_(damping) {
    const std::string where = "spring '" + this->name() + "'";
    require_non_negative(stiffness, "stiffness", where);
    require_non_negative(damping, "damping", where);
}

std::unique_ptr<Element> SpringDamper::clone() const {
    return std::make_unique<SpringDamper>(*this);
}

LawOutput SpringDamper::evaluate(const LawInput& in) const {
    return {stiffness_ * in.delta + damping_ * in.rate, stiffness_, damping_};
}

}  // namespace gearcore
