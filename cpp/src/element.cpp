#include "gearcore/element.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace gearcore {

Element::Element(std::string name, std::vector<Term> terms)
    : name_(std::move(name)), terms_(std::move(terms)) {}

double Element::rest_stiffness() const { return evaluate(LawInput{}).d_delta; }

double Element::rest_damping() const { return evaluate(LawInput{}).d_rate; }

int Element::mode_for(const LawInput& /*in*/, const int* /*crossing*/) const { return 0; }

void Element::surface_rates(const LawInput& /*in*/, double /*accel*/, double /*phase_accel*/,
                            double* dg, double* d2g) const {
    std::fill(dg, dg + num_surfaces(), 0.0);
    std::fill(d2g, d2g + num_surfaces(), 0.0);
}

double Element::time_to_surface(const LawInput& /*in*/, double /*accel*/) const {
    return num_surfaces() > 0 ? 0.0 : std::numeric_limits<double>::infinity();
}

double time_to_cover(double distance, double rate, double accel) {
    const double d = std::max(distance, 0.0);
    const double v = std::fabs(rate);
    const double denominator = v + std::sqrt(v * v + 4.0 * std::fabs(accel) * d);
    if (!(denominator > 0.0)) return std::numeric_limits<double>::infinity();
    return 2.0 * d / denominator;
}

}  // namespace gearcore
