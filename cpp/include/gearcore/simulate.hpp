// Time integration of a Model with SUNDIALS CVODE (the only place that touches CVODE).
#pragma once

#include <functional>
#include <vector>

#include "gearcore/model.hpp"
#include "gearcore/solution.hpp"

namespace gearcore {

enum class Method { bdf, adams };

struct SimulationOptions {
    double t0 = 0.0;
    double t_end = 1.0;
    double dt = 1e-4;  // output interval; samples t0 + k*dt, k = 0..round((t_end-t0)/dt)
    double rtol = 1e-8;
    // Absolute tolerance per state (size 2*num_free: positions then velocities);
    // empty: default_absolute_tolerances().
    std::vector<double> atol;
    Method method = Method::bdf;
    double max_step = 0.0;  // 0: default_max_step()
    long max_steps = 0;     // 0: default_max_steps()
    // Deviation state at t0 (layout of Network); empty: the model's initial conditions.
    std::vector<double> initial_state;
    // Polled every `interrupt_interval` steps with the time reached, s; returning true
    // stops the run (status kInterrupted, partial solution kept).
    std::function<bool(double t)> interrupted;
    long interrupt_interval = 200;
    // Chattering guard: more than `max_window_events` mode changes within
    // `event_window` seconds of simulated time ends the run (status kChattering).
    long max_window_events = 200;
    double event_window = 1e-5;
    // Integrate every DOF's acceleration^2 along the steps (Solution::
    // acceleration_square_integral) for exact RMS values. Costs 3 dense-output
    // evaluations per step and sample: about a third more time on small models.
    bool exact_rms = true;
};

// Status codes beyond CVODE's own flags.
constexpr int kInterrupted = -1001;
constexpr int kTooManySteps = -1002;  // reported with flag name CV_TOO_MUCH_WORK
constexpr int kChattering = -1004;    // reported with flag name CHATTERING

// Throws std::invalid_argument for bad options; solver failures are reported in
// Solution::status with the partial solution, never thrown.
Solution simulate(const Model& model, const SimulationOptions& options);

// Default absolute tolerances: rtol times each state's physical scale.
//   position scale L_i: 1e-6 (1 um or 1 urad), or the smallest clearance acting on the
//                       DOF (backlash / |coef|) if that is smaller. Not the backlash
//                       itself: a loaded contact deflects by nanometres, far less than
//                       the free play, and it is that deflection the atol must resolve;
//   velocity scale: L_i * max(omega_i, 1 rad/s), omega_i = sqrt(sum(coef^2 k) / J_i) the
//                       DOF's own stiffest connection at rest.
std::vector<double> default_absolute_tolerances(const Model& model, double rtol);

// Default step cap for a model with switching surfaces (contacts, stages): one eighth of
// the period of the fastest undamped mode of the linearization at rest (contacts
// closed), so a contact, which lasts about half that period, spans several steps.
// Infinity (no cap) for a model without switching surfaces or without stiffness. An
// element with exact friction (FrictionLaw::stick_slip) counts as switching, and on a
// prescribed DOF caps the step at an eighth of that DOF's fastest harmonic's period.
double default_max_step(const Model& model);

// Default step budget: 5e6 steps per simulated second, at least 5e5. It scales with the
// run's length (the 6-DOF gear pair takes ~5.5e5 steps per second at rtol 1e-8, so a
// fixed budget failed long runs) and still stops a run that crawls (a 1 s run gives up
// after ~15 s of a small model's steps).
long default_max_steps(double t0, double t_end);

// Number of output samples for (t0, t_end, dt); throws if t_end - t0 is not a multiple
// of dt within 1e-9 relative.
long output_samples(double t0, double t_end, double dt);

}  // namespace gearcore
