#include "gearcore/rattle.hpp"

#include <cmath>
#include <limits>
#include <map>

#include "gearcore/elements/drag.hpp"
#include "validate.hpp"

namespace gearcore {

double rattle_gain(double loose_inertia, double driving_radius, double drag_torque,
                   double loose_radius) {
    return loose_inertia * driving_radius / (drag_torque * loose_radius);
}

double rattle_level(double beta_rms) {
    if (std::isnan(beta_rms)) return beta_rms;
    if (!(beta_rms > 0.0)) return -std::numeric_limits<double>::infinity();
    return 20.0 * std::log10(beta_rms * std::sqrt(2.0));
}

double rattle_index(double loose_rms, double reference_rms) {
    return reference_rms > 0.0 ? loose_rms / reference_rms
                               : std::numeric_limits<double>::quiet_NaN();
}

ContactSummary contact_summary(const double* t, const int* element, const int* to_mode,
                               const double* rate, long n, int which, int mode_at_start,
                               double t_from, double t_to, double threshold) {
    ContactSummary out;
    int state = mode_at_start;
    double last = t_from;
    for (long i = 0; i < n; ++i) {
        if (element[i] != which || t[i] < t_from || t[i] > t_to) continue;
        if (to_mode[i] != 0 && std::fabs(rate[i]) > threshold) {
            ++out.impacts;
            out.approach_speed_sum += std::fabs(rate[i]);
            out.approach_speed_square_sum += rate[i] * rate[i];
        }
        if (state == 0) out.free_time += t[i] - last;
        state = to_mode[i];
        last = t[i];
    }
    if (state == 0) out.free_time += t_to - last;
    out.span = t_to - t_from;
    return out;
}

double contact_effective_mass(const Model& model, int element) {
    const ElementPtr& e = model.elements().at(static_cast<std::size_t>(element));
    std::map<int, double> coef;  // per DOF: an element may name a DOF in several terms
    for (const Term& term : e->terms()) coef[term.dof] += term.coef;
    double compliance = 0.0;
    for (const auto& [dof, c] : coef) {
        const Dof& d = model.dofs()[static_cast<std::size_t>(dof)];
        if (!d.prescribed) compliance += c * c / d.inertia;
    }
    return compliance > 0.0 ? 1.0 / compliance : std::numeric_limits<double>::infinity();
}

namespace {

// The mode a drag slides in at a steady relative rate: an exact Coulomb part acts by its
// slip state (0 at rest: no Coulomb force, as its tanh form gives there).
int sliding_mode(const Drag& drag, double rate) {
    if (drag.friction_law() != FrictionLaw::stick_slip) return 0;
    return rate > 0.0 ? 1 : rate < 0.0 ? -1 : 0;
}

}  // namespace

double nominal_drag_torque(const Model& model, int dof) {
    double total = 0.0;
    bool found = false;
    for (const ElementPtr& e : model.elements()) {
        const auto* drag = dynamic_cast<const Drag*>(e.get());
        if (!drag) continue;
        double rate = 0.0, coef = 0.0;
        for (const Term& term : drag->terms()) {
            rate += term.coef * model.dofs()[term.dof].nominal.speed;
            if (term.dof == dof) coef += term.coef;
        }
        if (coef == 0.0) continue;
        LawInput in;
        in.rate = rate;
        in.mode = sliding_mode(*drag, rate);
        total += std::abs(coef * drag->evaluate(in).force);
        found = true;
    }
    if (!found)
        invalid("rattle: no drag element acts on '" + model.dofs()[dof].name +
                "'; pass drag_torque= (N m)");
    return total;
}

double nominal_drag_power(const Model& model) {
    double total = 0.0;
    for (const ElementPtr& e : model.elements()) {
        const auto* drag = dynamic_cast<const Drag*>(e.get());
        if (drag == nullptr) continue;
        // The plain sum over the terms (as nominal_drag_torque), not Network's snapped one.
        LawInput in;
        for (const Term& term : drag->terms())
            in.rate += term.coef * model.dofs()[static_cast<size_t>(term.dof)].nominal.speed;
        in.mode = sliding_mode(*drag, in.rate);
        total += drag->evaluate(in).force * in.rate;
    }
    return total;
}

}  // namespace gearcore
