// What a simulation returns: signals on the uniform output grid, statistics, status.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace gearcore {

struct SolverStats {
    long steps = 0;
    long rhs_evals = 0;
    long jac_evals = 0;
    long root_evals = 0;
    long events = 0;
    long error_test_failures = 0;
    long nonlinear_convergence_failures = 0;
    long reinitializations = 0;
};

// The fields of SolverStats by name, in declaration order: the one list every consumer
// (the Python dict and the sweep's table columns) reads them from.
struct SolverStatsField {
    const char* name;
    long SolverStats::* member;
};
inline constexpr SolverStatsField kSolverStatsFields[] = {
    {"steps", &SolverStats::steps},
    {"rhs_evals", &SolverStats::rhs_evals},
    {"jac_evals", &SolverStats::jac_evals},
    {"root_evals", &SolverStats::root_evals},
    {"events", &SolverStats::events},
    {"error_test_failures", &SolverStats::error_test_failures},
    {"nonlinear_convergence_failures", &SolverStats::nonlinear_convergence_failures},
    {"reinitializations", &SolverStats::reinitializations},
};
inline constexpr std::size_t kNumSolverStatsFields =
    sizeof(kSolverStatsFields) / sizeof(kSolverStatsFields[0]);
static_assert(sizeof(SolverStats) == kNumSolverStatsFields * sizeof(long),
              "kSolverStatsFields must list every field of SolverStats");

// A change of an element's mode (contact side, stage) located by the root finder.
struct Event {
    double t = 0.0;
    int element = -1;
    int from_mode = 0;
    int to_mode = 0;
    double rate = 0.0;  // the element's delta' at the event (approach speed at an impact)
};

struct Solution {
    std::vector<std::string> dof_names;
    std::vector<std::string> element_names;
    std::vector<bool> prescribed;

    // Output grid and signals. Signals are stored per channel: channel c of sample k is
    // at [c * capacity + k], so one DOF's history is contiguous.
    std::vector<double> t;
    long capacity = 0;  // samples requested
    long filled = 0;    // samples computed (less than capacity after a failure)
    std::vector<double> position, velocity, acceleration;  // [dof][sample], absolute
    // Integral of acceleration^2 from t0 to each sample, step by step from the solver's
    // dense output (steps never straddle an event; prescribed DOFs in closed form): RMS values over
    // any window of samples are exact to the integration tolerance, whatever dt is.
    std::vector<double> acceleration_square_integral;  // [dof][sample]
    bool exact_rms = false;         // whether acceleration_square_integral was computed
    std::vector<double> force;      // [element][sample]
    std::vector<double> reaction;   // [dof][sample], 0 if free
    std::vector<signed char> mode;  // [element][sample]
    std::vector<Event> events;

    SolverStats stats;

    // 0 on success, else the CVODE flag (negative) or a gearcore failure code.
    int status = 0;
    std::string flag_name = "CV_SUCCESS";
    std::string message;
    double t_reached = 0.0;
    // Deviation state at t_reached (the layout of Network), to continue a run.
    std::vector<double> final_state;

    void allocate(long samples, int dofs, int elements);
    bool ok() const { return status == 0; }
};

// Bytes one output sample of a model with `dofs` DOFs and `elements` elements takes in a
// Solution (allocate): the time; position, velocity, acceleration, the acceleration^2
// integral and the reaction per DOF (float64 each); the force (float64) and the mode
// (1 byte) per element. What an output budget is checked against before a run.
double output_bytes_per_sample(std::size_t dofs, std::size_t elements);

// The exact RMS acceleration of DOF `dof` over samples first..last (first < last < filled)
// from the solver's quadrature of a^2: sqrt((I(last) - I(first)) / (t(last) - t(first))).
// Requires a run with exact_rms; throws std::invalid_argument otherwise.
double exact_rms(const Solution& sol, int dof, long first, long last);
// The same from one DOF's running integral of a^2 and the sample times (n samples each):
// what a Solution saved to a file still has.
double exact_rms(const double* square_integral, const double* t, long n, long first, long last);

}  // namespace gearcore
