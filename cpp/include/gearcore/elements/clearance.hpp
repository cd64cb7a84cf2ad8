// Clearance (backlash dead zone): free inside |delta| < b/2, a spring-damper in contact.
//
// Penetration p = delta - b/2 on the positive flank (contact when p > 0) and
// p = delta + b/2 on the negative one (contact when p < 0); with f_c = k p, f_d = c delta':
//   elastobacklash (Modelica ElastoBacklash):  f = f_c + min(f_c, f_d), zero when
//       f_c + f_d <= 0: continuous at contact onset, damping never more than the spring;
//   kelvin_voigt (Modelica ElastoBacklash2):   f = max(0, f_c + f_d): jumps by c delta' at
//       onset.
// (mirrored on the negative flank). Neither ever pulls. The mode (-1, 0, +1) is the
// geometric contact state; the surfaces delta = -b/2 and delta = +b/2 are events. Inside
// a contact mode the law is continued across its surface by the same formula with the
// no-pull clamp: for a separating contact that is zero, the free law, so a step that
// overshoots the exit before the root is located sees the right force (ElastoBacklash's
// continuation is zero for an approaching one too). The clamp and the min() are kinks,
// not events.
#pragma once

#include "gearcore/element.hpp"

namespace gearcore {

enum class ContactLaw { elastobacklash, kelvin_voigt };

class Clearance final : public Element {
public:
    // stiffness N/m (N m/rad) of delta, backlash the total free play in units of delta,
    // damping N s/m (N m s/rad), active in contact only.
    Clearance(std::string name, std::vector<Term> terms, double stiffness, double backlash,
              double damping, ContactLaw law);

    std::unique_ptr<Element> clone() const override;
    const char* kind() const override { return "clearance"; }
    LawOutput evaluate(const LawInput& in) const override;
    double rest_stiffness() const override { return stiffness_; }  // contact closed
    double rest_damping() const override { return damping_; }
    double deflection_scale() const override { return backlash_; }

    int num_surfaces() const override { return 2; }
    void surfaces(const LawInput& in, double* g) const override;
    int mode_for(const LawInput& in, const int* crossing) const override;
    void surface_rates(const LawInput& in, double accel, double phase_accel, double* dg,
                       double* d2g) const override;
    // In free flight, the time to close the nearer gap; in contact 0 (fixed cap).
    double time_to_surface(const LawInput& in, double accel) const override;

    double stiffness() const { return stiffness_; }
    double backlash() const { return backlash_; }
    double damping() const { return damping_; }
    ContactLaw law() const { return law_; }

    // Width of the separation band as a fraction of the backlash (see surfaces()).
    static constexpr double kSeparationBand = 1e-8;

private:
    double band() const;

    double stiffness_;
    double backlash_;
    double damping_;
    ContactLaw law_;
};

}  // namespace gearcore
