// Default tolerances, step cap and output grid: the documented rules of simulate.hpp.
#include <algorithm>
#include <cmath>
#include <limits>

#include "gearcore/linearization.hpp"
#include "gearcore/simulate.hpp"
#include "validate.hpp"

namespace gearcore {

long default_max_steps(double t0, double t_end) {
    constexpr double kPerSecond = 5e6;
    constexpr long kAtLeast = 500000;
    const double budget = std::ceil(kPerSecond * std::abs(t_end - t0));
    // Bounded so the conversion is defined where long has 32 bits too.
    const double most = static_cast<double>(std::numeric_limits<long>::max() / 2);
    return budget < most ? std::max(kAtLeast, static_cast<long>(budget))
                         : std::numeric_limits<long>::max() / 2;
}

std::vector<double> default_absolute_tolerances(const Model& model, double rtol) {
    require_positive(rtol, "rtol", "default_absolute_tolerances");
    const auto& dofs = model.dofs();
    const size_t n = dofs.size();
    std::vector<double> length(n, 1e-6), stiffness(n, 0.0);
    for (const ElementPtr& e : model.elements()) {
        const double scale = e->deflection_scale();
        const double k = e->rest_stiffness();
        for (const Term& t : e->terms()) {
            if (scale > 0.0) length[t.dof] = std::min(length[t.dof], scale / std::abs(t.coef));
            stiffness[t.dof] += t.coef * t.coef * k;
        }
    }
    std::vector<double> atol;
    std::vector<double> vel;
    for (size_t i = 0; i < n; ++i) {
        if (dofs[i].prescribed) continue;
        const double omega = std::sqrt(stiffness[i] / dofs[i].inertia);
        atol.push_back(rtol * length[i]);
        vel.push_back(rtol * length[i] * std::max(omega, 1.0));
    }
    atol.insert(atol.end(), vel.begin(), vel.end());
    return atol;
}

double default_max_step(const Model& model) {
    // Without switching surfaces there is nothing a long step could skip: CVODE's error
    // test alone controls the step.
    bool switching = false;
    // An exact friction (its rate surface) on a prescribed DOF follows the imposed
    // motion, which no free state's error test resolves: an eighth of its fastest
    // harmonic's period, so the rate cannot cross zero and back inside one step.
    double imposed = std::numeric_limits<double>::infinity();
    for (const ElementPtr& e : model.elements()) {
        switching = switching || e->num_surfaces() > 0;
        if (!(e->friction_limit(LawInput{}) >= 0.0)) continue;
        switching = true;
        for (const Term& t : e->terms()) {
            const Dof& d = model.dofs()[static_cast<size_t>(t.dof)];
            if (!d.prescribed) continue;
            for (const Harmonic& h : d.harmonics)
                if (h.omega > 0.0) imposed = std::min(imposed, 2.0 * M_PI / h.omega / 8.0);
        }
    }
    if (!switching) return std::numeric_limits<double>::infinity();
    const Eigen::VectorXd omega = natural_frequencies(model);
    if (omega.size() == 0 || omega.maxCoeff() <= 0.0) return imposed;
    const double period = 2.0 * M_PI / omega.maxCoeff();
    return std::min(imposed, period / 8.0);
}

long output_samples(double t0, double t_end, double dt) {
    require_finite(t0, "t0", "simulate");
    require_finite(t_end, "t_end", "simulate");
    require_positive(dt, "dt", "simulate");
    const double span = t_end - t0;
    if (!(span > 0.0))
        invalid("simulate: t_end must be greater than t0, got t_end=" + format_value(t_end) +
                ", t0=" + format_value(t0));
    if (dt > span * (1.0 + 1e-9))
        invalid("simulate: dt must not exceed t_end - t0, got dt=" + format_value(dt) +
                ", t_end - t0=" + format_value(span));
    const double steps = std::round(span / dt);
    if (std::abs(steps * dt - span) > 1e-9 * span)
        invalid("simulate: t_end - t0 must be a multiple of dt (within 1e-9 relative), got t_end=" +
                format_value(t_end) + ", dt=" + format_value(dt) + " (ratio " +
                format_value(span / dt) + ")");
    if (steps > 1e12) invalid("simulate: too many output samples: " + format_value(steps + 1));
    return static_cast<long>(steps) + 1;
}

}  // namespace gearcore
