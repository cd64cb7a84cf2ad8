// Rattle criteria of the neutral-rattle paper (Wang et al., seeds/001): the arithmetic
// every caller (Python's metrics and recordings, the sweep reducers, the C API) shares.
#pragma once

#include "gearcore/model.hpp"

namespace gearcore {

// beta = gain * theta3'' with gain = I4 R3 / (T_d4 R4): the driving gear's acceleration
// over the loose gear's threshold acceleration T_d4 R4 / (I4 R3). The callers validate
// the arguments (a drag torque must be positive).
double rattle_gain(double loose_inertia, double driving_radius, double drag_torque,
                   double loose_radius);

// L_beta = 20 log10(beta_rms sqrt 2) dB (the paper's beta_rms / 0.707): 0 dB is a
// sinusoidal beta of amplitude 1, the threshold; -inf for 0, NaN stays NaN.
double rattle_level(double beta_rms);

// RI = rms(loose gear acceleration) / rms(reference acceleration); NaN if the reference
// does not move.
double rattle_index(double loose_rms, double reference_rms);

// Contact onsets and free flight of one element over [t_from, t_to] from its located
// events (arrays of n events: time, element, mode entered, delta' there): impacts are
// entries into contact faster than `threshold`; free time integrates mode 0 exactly
// between events, starting from `mode_at_start` (the element's mode at t_from). Over the
// impacts counted, the sums of the approach speed |delta'| and of its square: times the
// contact's effective mass (contact_effective_mass) they are the approach momentum and
// twice the approach kinetic energy.
struct ContactSummary {
    long impacts = 0;
    double free_time = 0.0;
    double span = 0.0;
    double approach_speed_sum = 0.0;
    double approach_speed_square_sum = 0.0;
};
ContactSummary contact_summary(const double* t, const int* element, const int* to_mode,
                               const double* rate, long n, int which, int mode_at_start,
                               double t_from, double t_to, double threshold);

// The mass (kg, or kg m^2 for unit arms) that an impact of element `element` stops along
// its deflection delta = sum coef_i q_i: 1 / sum over its free DOFs of c_d^2 / m_d, with
// c_d the sum of the element's coefficients on DOF d and m_d its inertia (a prescribed
// DOF is infinitely heavy). Infinite if every DOF is prescribed. Throws
// std::out_of_range for an element index outside the model.
double contact_effective_mass(const Model& model, int element);

// The drag torque (N m or N) on DOF `dof` at the nominal speeds: the sum over the drag
// elements acting on it of |c f(delta'_nominal)|, c its coefficient. Throws
// std::invalid_argument naming the DOF when no drag element acts on it.
double nominal_drag_torque(const Model& model, int dof);

// Power (W) the drag elements dissipate when every DOF moves at its nominal speed: the
// sum over the drag elements, in model order, of f(v) * v, v the nominal rate of the
// element's deflection (the sum of coef * speed over its terms, as nominal_drag_torque)
// and f its drag law. What a torque-driven driveline's mean torque must supply.
double nominal_drag_power(const Model& model);

}  // namespace gearcore
