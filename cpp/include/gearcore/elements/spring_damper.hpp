// Linear spring-damper: f = k*delta + c*delta'. Shafts, bearings, a clutch main spring.
#pragma once

#include "gearcore/element.hpp"

namespace gearcore {

class SpringDamper final : public Element {
public:
    // stiffness in N/m or N m/rad, damping in N s/m or N m s/rad (per unit of delta).
    SpringDamper(std::string name, std::vector<Term> terms, double stiffness, double damping);

    std::unique_ptr<Element> clone() const override;
    const char* kind() const override { return "spring"; }
    LawOutput evaluate(const LawInput& in) const override;

    double stiffness() const { return stiffness_; }
    double damping() const { return damping_; }

private:
    double stiffness_;
    double damping_;
};

}  // namespace gearcore
