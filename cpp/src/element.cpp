#include "gearcore/element.hpp"

#include <utility>

namespace gearcore {

Element::Element(std::string name, std::vector<Term> terms)
    : name_(std::move(name)), terms_(std::move(terms)) {}

double Element::rest_stiffness() const { return evaluate(LawInput{}).d_delta; }

double Element::rest_damping() const { return evaluate(LawInput{}).d_rate; }

int Element::mode_for(const LawInput& /*in*/, const int* /*crossing*/) const { return 0; }

}  // namespace gearcore
