#include "gearcore/elements/clearance.hpp"

#include <algorithm>
#include <utility>

#include "validate.hpp"

namespace gearcore {

namespace {

// The positive-flank law for penetration p > 0 continued to p <= 0, where it is zero.
// Returns f >= 0 and its partials.
LawOutput flank(double p, double rate, double k, double c, ContactLaw law) {
    const double fc = k * p;
    const double fd = c * rate;
    if (law == ContactLaw::kelvin_voigt) {
        if (fc + fd <= 0.0) return {};
        return {fc + fd, k, c};
    }
    // elastobacklash: max(0, fc + min(fc, fd)); for p <= 0 this is 0.
    if (fd < fc) {
        if (fc + fd <= 0.0) return {};
        return {fc + fd, k, c};
    }
    if (fc <= 0.0) return {};
    return {2.0 * fc, 2.0 * k, 0.0};
}

}  // namespace

Clearance::Clearance(std::string name, std::vector<Term> terms, double stiffness, double backlash,
                     double damping, ContactLaw law)
    : Element(std::move(name), std::move(terms)), stiffness_(stiffness), backlash_(backlash),
      damping_(damping), law_(law) {
    const std::string where = "clearance '" + this->name() + "'";
    require_positive(stiffness, "stiffness", where);
    require_non_negative(backlash, "backlash", where);
    require_non_negative(damping, "damping", where);
}

std::unique_ptr<Element> Clearance::clone() const { return std::make_unique<Clearance>(*this); }

LawOutput Clearance::evaluate(const LawInput& in) const {
    const double half = 0.5 * backlash_;
    if (in.mode > 0) return flank(in.delta - half, in.rate, stiffness_, damping_, law_);
    if (in.mode < 0) {
        // Mirror: the negative flank is the positive one of -delta, force sign flipped.
        const LawOutput m = flank(-(in.delta + half), -in.rate, stiffness_, damping_, law_);
        return {-m.force, m.d_delta, m.d_rate};
    }
    return {};
}

// Contact begins at |delta| = b/2 and ends at |delta| = b/2 - band: a separation must
// move the flanks apart by more than the solver's noise. Without the band, a slow
// approach (1e-5 m/s) right after a re-initialization, whose first steps are ~1e-13 s,
// flips the contact at every step on corrector noise and trips the chattering guard.
// Inside the band the laws carry no force from the penetration (p < 0), so the physics
// is unchanged.
double Clearance::band() const { return kSeparationBand * backlash_; }

void Clearance::surfaces(const LawInput& in, double* g) const {
    const double half = 0.5 * backlash_;
    g[0] = in.delta - half + (in.mode > 0 ? band() : 0.0);  // positive flank: contact when > 0
    g[1] = in.delta + half - (in.mode < 0 ? band() : 0.0);  // negative flank: contact when < 0
}

void Clearance::surface_rates(const LawInput& in, double accel, double /*phase_accel*/, double* dg,
                              double* d2g) const {
    dg[0] = dg[1] = in.rate;  // both surfaces are delta minus a constant
    d2g[0] = d2g[1] = accel;
}

double Clearance::time_to_surface(const LawInput& in, double accel) const {
    if (in.mode != 0) return 0.0;
    const double half = 0.5 * backlash_;
    return time_to_cover(std::min(half - in.delta, in.delta + half), in.rate, accel);
}

int Clearance::mode_for(const LawInput& in, const int* crossing) const {
    // At a root the surface value is zero to rounding: the crossing direction decides.
    if (crossing[0] > 0) return +1;
    if (crossing[1] < 0) return -1;
    if (crossing[0] < 0 || crossing[1] > 0) return 0;
    const double half = 0.5 * backlash_;
    if (in.delta - half + (in.mode > 0 ? band() : 0.0) > 0.0) return +1;
    if (in.delta + half - (in.mode < 0 ? band() : 0.0) < 0.0) return -1;
    return 0;
}

}  // namespace gearcore
