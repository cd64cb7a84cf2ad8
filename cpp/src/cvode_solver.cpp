// The one place that talks to SUNDIALS CVODE.
//
// CVODE steps in CV_ONE_STEP mode; output samples are interpolated from its dense output
// (CVodeGetDky), never by stopping at each sample. Element switching surfaces are CVODE
// root functions; at a root the element modes are re-derived and, if one changed, CVODE
// is re-initialized so no step straddles a kink or jump of the law. C++ exceptions from
// the model are caught in the callbacks (they must not unwind through CVODE's C frames)
// and rethrown after CVODE has returned.
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_version.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "gearcore/simulate.hpp"
#include "network.hpp"
#include "validate.hpp"

namespace gearcore {

namespace {

struct Callbacks {
    Network* network = nullptr;
    std::exception_ptr error;
    bool non_finite = false;
    std::string cvode_message;
};

int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
    auto* cb = static_cast<Callbacks*>(data);
    try {
        if (!cb->network->derivatives(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot))) {
            cb->non_finite = true;
            return 1;  // recoverable: CVODE retries with a smaller step, then fails
        }
        return 0;
    } catch (...) {
        cb->error = std::current_exception();
        return -1;
    }
}

int jacobian(sunrealtype t, N_Vector y, N_Vector /*fy*/, SUNMatrix jac, void* data,
             N_Vector /*tmp1*/, N_Vector /*tmp2*/, N_Vector /*tmp3*/) {
    auto* cb = static_cast<Callbacks*>(data);
    try {
        cb->network->jacobian(t, N_VGetArrayPointer(y), SUNDenseMatrix_Data(jac),
                              static_cast<int>(SUNDenseMatrix_Rows(jac)));
        return 0;
    } catch (...) {
        cb->error = std::current_exception();
        return -1;
    }
}

int roots(sunrealtype t, N_Vector y, sunrealtype* g, void* data) {
    auto* cb = static_cast<Callbacks*>(data);
    try {
        cb->network->surfaces(t, N_VGetArrayPointer(y), g);
        return 0;
    } catch (...) {
        cb->error = std::current_exception();
        return -1;
    }
}

#if SUNDIALS_VERSION_MAJOR < 7
void error_handler(int /*code*/, const char* /*module*/, const char* function, char* msg,
                   void* data) {
    auto* cb = static_cast<Callbacks*>(data);
    cb->cvode_message = std::string(function) + ": " + msg;
}
#endif

// Owns every SUNDIALS object of one run; one SUNContext per run, nothing shared.
struct CvodeHandles {
    SUNContext context = nullptr;
    void* memory = nullptr;
    N_Vector y = nullptr;
    N_Vector work = nullptr;
    N_Vector quad = nullptr;
    SUNMatrix matrix = nullptr;
    SUNLinearSolver linear_solver = nullptr;
    int size = 0;        // states
    int lmm = 0;         // CV_BDF or CV_ADAMS
    bool ready = false;  // fully set up: reusable by the next run of the same size and method

    CvodeHandles() {
#if SUNDIALS_VERSION_MAJOR >= 7
        if (SUNContext_Create(SUN_COMM_NULL, &context) != 0) throw std::bad_alloc();
#else
        if (SUNContext_Create(nullptr, &context) != 0) throw std::bad_alloc();
#endif
    }
    ~CvodeHandles() {
        if (memory) CVodeFree(&memory);
        if (linear_solver) SUNLinSolFree(linear_solver);
        if (matrix) SUNMatDestroy(matrix);
        if (y) N_VDestroy(y);
        if (work) N_VDestroy(work);
        if (quad) N_VDestroy(quad);
        if (context) SUNContext_Free(&context);
    }
    CvodeHandles(const CvodeHandles&) = delete;
    CvodeHandles& operator=(const CvodeHandles&) = delete;
};

// Each thread keeps the CVODE instance of its last run and re-initializes it for the
// next run of the same size and method (CVodeReInit, as after every event): creating and
// freeing CVODE's memory, vectors and dense solver is ~15 % of a small model's run. Every
// option a run sets is set again, so a reused instance behaves as a fresh one (tested bit
// for bit). Per thread, so nothing is shared between concurrent simulations.
thread_local std::unique_ptr<CvodeHandles> t_reusable;

// CVodeGetReturnFlagName returns a string the caller must free.
std::string flag_name(int flag) {
    char* name = CVodeGetReturnFlagName(flag);
    std::string out = name ? name : "CV_UNKNOWN";
    free(name);
    return out;
}

void check_setup(int flag, const char* call) {
    if (flag != CV_SUCCESS)
        throw std::runtime_error(std::string("CVODE setup failed in ") + call + ": " +
                                 flag_name(flag));
}

// CVodeReInit resets CVODE's counters, so they are added up at every re-initialization.
void accumulate_stats(void* mem, SolverStats& total) {
    long v = 0;
    CVodeGetNumSteps(mem, &v);
    total.steps += v;
    CVodeGetNumRhsEvals(mem, &v);
    total.rhs_evals += v;
    CVodeGetNumJacEvals(mem, &v);
    total.jac_evals += v;
    CVodeGetNumGEvals(mem, &v);
    total.root_evals += v;
    CVodeGetNumErrTestFails(mem, &v);
    total.error_test_failures += v;
    CVodeGetNumNonlinSolvConvFails(mem, &v);
    total.nonlinear_convergence_failures += v;
}

// Running integral of every DOF's squared acceleration.
//
// Free DOFs: for each solver step, the accelerations at the step's three right-Radau
// nodes (the derivative of CVODE's interpolating polynomial for the velocity states; no
// model evaluation) define a quadratic in time on the step. Its square is integrated
// exactly (3-point Gauss on the quadratic) over any part of the step, so an output time
// inside the step costs no further dense output, the pieces of a step always add up to the
// whole, and a whole step equals 3-point Radau quadrature (exact to degree 4). The end node
// is the step's end: its rates serve the adaptive step cap. The step never straddles an
// event. Prescribed DOFs: closed form from their harmonics, independent of the steps.
class SquareIntegrals {
public:
    SquareIntegrals(const Network& network, void* cvode, N_Vector scratch, double t0)
        : network_(network), cvode_(cvode), scratch_(scratch), t0_(t0), t_mark_(t0), t_start_(t0),
          t_end_(t0), end_rates_(static_cast<size_t>(network.num_states()), 0.0) {
        for (int i = 0; i < network.num_dofs(); ++i)
            if (network.is_free(i)) free_.push_back(i);
        total_.assign(free_.size(), 0.0);
        coef_.assign(3 * free_.size(), 0.0);
        node_acc_.assign(3 * free_.size(), 0.0);
    }

    // Sample the step CVODE just took, from the last mark to t_end (the step's end, or a
    // root inside it).
    void sample_step(double t_end) {
        t_start_ = t_mark_;
        t_end_ = t_end;
        have_end_rates_ = false;
        if (!(t_end > t_start_)) return;
        static const double kRoot6 = std::sqrt(6.0);
        const double nodes[3] = {(4.0 - kRoot6) / 10.0, (4.0 + kRoot6) / 10.0, 1.0};
        const size_t m = free_.size();
        for (int g = 0; g < 3; ++g) {
            const double t = g == 2 ? t_end : t_start_ + nodes[g] * (t_end - t_start_);
            if (CVodeGetDky(cvode_, t, 1, scratch_) != CV_SUCCESS)  // inside the last step
                throw std::logic_error("exact RMS: no dense output at t=" + format_value(t));
            const double* ydot = N_VGetArrayPointer(scratch_);
            for (size_t i = 0; i < m; ++i)
                node_acc_[g * m + i] = network_.free_acceleration(free_[i], ydot);
        }
        const double* ydot = N_VGetArrayPointer(scratch_);
        std::copy(ydot, ydot + end_rates_.size(), end_rates_.begin());
        have_end_rates_ = true;
        // Newton form through (x1, a1), (x2, a2), (1, a3), expanded to c0 + c1 u + c2 u^2.
        const double x1 = nodes[0], x2 = nodes[1];
        for (size_t i = 0; i < m; ++i) {
            const double a1 = node_acc_[i], a2 = node_acc_[m + i], a3 = node_acc_[2 * m + i];
            const double d1 = (a2 - a1) / (x2 - x1);
            const double d2 = ((a3 - a2) / (1.0 - x2) - d1) / (1.0 - x1);
            coef_[3 * i] = a1 - d1 * x1 + d2 * x1 * x2;
            coef_[3 * i + 1] = d1 - d2 * (x1 + x2);
            coef_[3 * i + 2] = d2;
        }
    }
    // y' at the end of the sampled step; null if it was empty.
    const double* end_rates() const { return have_end_rates_ ? end_rates_.data() : nullptr; }

    // Extend to t, within the sampled step.
    void advance_to(double t) {
        const double span = t_end_ - t_start_;
        const double half = 0.5 * (t - t_mark_);
        if (!(half > 0.0) || !(span > 0.0)) return;
        static const double kNode = std::sqrt(0.6);
        const double mid = t_mark_ + half;
        const double u[3] = {(mid - kNode * half - t_start_) / span, (mid - t_start_) / span,
                             (mid + kNode * half - t_start_) / span};
        const double w[3] = {5.0 / 9.0 * half, 8.0 / 9.0 * half, 5.0 / 9.0 * half};
        for (size_t i = 0; i < free_.size(); ++i) {
            const double* c = &coef_[3 * i];
            double sum = 0.0;
            for (int g = 0; g < 3; ++g) {
                const double a = c[0] + u[g] * (c[1] + u[g] * c[2]);
                sum += w[g] * a * a;
            }
            total_[i] += sum;
        }
        t_mark_ = t;
    }

    // Write the integrals from t0 to the mark (the output time just reached) to sample k.
    void store(Solution& sol, long k) const {
        const size_t cap = static_cast<size_t>(sol.capacity);
        for (size_t i = 0; i < free_.size(); ++i)
            sol.acceleration_square_integral[static_cast<size_t>(free_[i]) * cap + k] = total_[i];
        for (int i = 0; i < network_.num_dofs(); ++i)
            if (!network_.is_free(i))
                sol.acceleration_square_integral[static_cast<size_t>(i) * cap + k] =
                    network_.prescribed_accel_square_integral(i, t0_, t_mark_);
    }

private:
    const Network& network_;
    void* cvode_;
    N_Vector scratch_;
    double t0_, t_mark_, t_start_, t_end_;
    bool have_end_rates_ = false;
    std::vector<int> free_;
    std::vector<double> total_, coef_, node_acc_, end_rates_;
};

// Crossings hidden inside one step (grazes). CVODE compares the signs of the surfaces at
// the ends of each step only, so a contact approached with a small overlap, entered and
// left within one step, goes unseen. The rule: after every step without a reported root,
// a surface with the same sign at both ends whose rate points towards zero at the start
// and away from it at the end has an extremum inside the step. Unless the cubic Hermite
// interpolant of (g, g') at the ends keeps that extremum farther from zero than the dip
// itself (a 100 % margin on the interpolant), the extremum is located on the dense
// output (regula falsi on g', a few evaluations) and, where g has changed sign there,
// the first crossing is located (Illinois on g of the dense output, to CVODE's own root
// tolerance) and handled as a root. This finds every crossing of a surface whose g has
// at most one extremum per step: g' has at most one zero in a step shorter than a
// quarter of the shortest period of its motion, which the step cap ensures near a
// surface (an eighth of the fastest contact period).
class GrazeCheck {
public:
    GrazeCheck(Network& network, void* cvode, N_Vector scratch, int n_roots)
        : network_(network), cvode_(cvode), scratch_(scratch), g0_(n_roots), dg0_(n_roots),
          g1_(n_roots), dg1_(n_roots), g_(n_roots), dg_(n_roots) {}

    // g and g' where the next step starts (t0, a re-initialization), in the current modes.
    void restart(double t, const double* y) {
        t0_ = t;
        network_.surfaces_and_slopes(t, y, g0_.data(), dg0_.data());
    }

    // After a step to t1 (state y1) with no root reported: true if a crossing hidden in
    // it was found, with its time, the state there in `state` and the directions in
    // `crossing` (+1 rising, -1 falling, 0 elsewhere). Otherwise t1 becomes the start.
    bool find(double t1, const double* y1, double* t_root, double* state, int* crossing) {
        network_.surfaces_and_slopes(t1, y1, g1_.data(), dg1_.data());
        const double span = t1 - t0_;
        double first = t1;
        int found = -1;
        for (size_t i = 0; i < g0_.size() && span > 0.0; ++i) {
            const double a = g0_[i], b = g1_[i];
            if (a == 0.0 || b == 0.0 || (a > 0.0) != (b > 0.0)) continue;
            const double side = a > 0.0 ? 1.0 : -1.0;
            if (!(side * dg0_[i] < 0.0 && side * dg1_[i] > 0.0)) continue;
            double t = 0.0;
            if (hidden_crossing(i, side, span, &t) && t < first) {
                first = t;
                found = static_cast<int>(i);
            }
        }
        if (found < 0) {
            t0_ = t1;
            g0_.swap(g1_);
            dg0_.swap(dg1_);
            return false;
        }
        *t_root = first;
        dense_state(first);
        std::copy(N_VGetArrayPointer(scratch_),
                  N_VGetArrayPointer(scratch_) + network_.num_states(), state);
        network_.surfaces_and_slopes(first, state, g_.data(), dg_.data());
        for (size_t i = 0; i < g0_.size(); ++i) {
            const bool changed = g0_[i] != 0.0 && (g_[i] == 0.0 || (g_[i] > 0.0) != (g0_[i] > 0.0));
            crossing[i] = changed ? (g0_[i] < 0.0 ? 1 : -1) : 0;
        }
        crossing[found] = g0_[static_cast<size_t>(found)] < 0.0 ? 1 : -1;
        return true;
    }

private:
    void dense_state(double t) {
        if (CVodeGetDky(cvode_, t, 0, scratch_) != CV_SUCCESS)  // inside the last step
            throw std::logic_error("graze check: no dense output at t=" + format_value(t));
    }
    // g_i and g_i' of the dense output at t.
    void probe(size_t i, double t, double* g, double* dg) {
        dense_state(t);
        network_.surfaces_and_slopes(t, N_VGetArrayPointer(scratch_), g_.data(), dg_.data());
        *g = g_[i];
        *dg = dg_[i];
    }

    bool hidden_crossing(size_t i, double side, double span, double* t_root) {
        const double ga = g0_[i], gb = g1_[i];
        const double sa = dg0_[i] * span, sb = dg1_[i] * span;  // slopes per unit of u
        // The extremum of the Hermite cubic near the zero of its linearly interpolated slope.
        double u = sa / (sa - sb);
        const double h00 = (1 + 2 * u) * (1 - u) * (1 - u), h10 = u * (1 - u) * (1 - u);
        const double h01 = u * u * (3 - 2 * u), h11 = u * u * (u - 1);
        const double estimate = h00 * ga + h10 * sa + h01 * gb + h11 * sb;
        const double nearer = side * std::min(side * ga, side * gb);
        if (side * estimate > 0.0 && std::abs(estimate) > std::abs(estimate - nearer)) return false;
        // Regula falsi on g' between the ends, for the extremum.
        double ta = t0_, tb = t0_ + span, da = dg0_[i], db = dg1_[i];
        double t_cross = -1.0;
        for (int it = 0; it < 8; ++it) {
            double t = ta + (tb - ta) * da / (da - db);
            t = std::clamp(t, ta + 0.01 * (tb - ta), tb - 0.01 * (tb - ta));
            double g, dg;
            probe(i, t, &g, &dg);
            if (!(side * g > 0.0)) {
                t_cross = t;
                break;
            }
            if (side * dg < 0.0) {
                ta = t;
                da = dg;
            } else {
                tb = t;
                db = dg;
            }
            if (tb - ta <= 1e-6 * span) break;
        }
        if (t_cross < 0.0) return false;
        // Illinois between the step's start (side) and t_cross (the other side, or 0).
        double lo = t0_, hi = t_cross, glo = ga, ghi = 0.0, unused = 0.0;
        probe(i, hi, &ghi, &unused);
        const double tolerance = 100.0 * 2.2e-16 * (std::abs(hi) + span);
        int kept = 0;
        for (int it = 0; it < 100 && hi - lo > tolerance; ++it) {
            double t = glo == ghi ? 0.5 * (lo + hi) : hi - ghi * (hi - lo) / (ghi - glo);
            t = std::clamp(t, lo + 0.5 * tolerance, hi - 0.5 * tolerance);
            double g;
            probe(i, t, &g, &unused);
            if (side * g > 0.0) {
                lo = t;
                glo = g;
                if (kept == -1) ghi *= 0.5;
                kept = -1;
            } else {
                hi = t;
                ghi = g;
                if (kept == 1) glo *= 0.5;
                kept = 1;
            }
        }
        *t_root = hi;  // as CVODE: the first point past the crossing
        return true;
    }

    Network& network_;
    void* cvode_;
    N_Vector scratch_;
    double t0_ = 0.0;
    std::vector<double> g0_, dg0_, g1_, dg1_, g_, dg_;
};

long steps_so_far(void* mem, const SolverStats& before) {
    long v = 0;
    CVodeGetNumSteps(mem, &v);
    return before.steps + v;
}

}  // namespace

Solution simulate(const Model& model, const SimulationOptions& opt) {
    const long samples = output_samples(opt.t0, opt.t_end, opt.dt);
    require_positive(opt.rtol, "rtol", "simulate");
    if (opt.rtol < 1e-15 || opt.rtol > 1.0)
        invalid("simulate: rtol must lie in [1e-15, 1], got " + format_value(opt.rtol));
    if (!(opt.max_step >= 0.0))  // NaN fails too
        invalid("simulate: max_step must be positive (0 for the default), got " +
                format_value(opt.max_step));
    if (opt.max_steps < 0)
        invalid("simulate: max_steps must be positive (0 for the default), got " +
                std::to_string(opt.max_steps));
    const long max_steps = opt.max_steps > 0 ? opt.max_steps : default_max_steps(opt.t0, opt.t_end);
    if (opt.max_window_events <= 0)
        invalid("simulate: max_window_events must be positive, got " +
                std::to_string(opt.max_window_events));
    require_positive(opt.event_window, "event_window", "simulate");
    if (opt.interrupt_interval <= 0)
        invalid("simulate: interrupt_interval must be positive, got " +
                std::to_string(opt.interrupt_interval));

    Network network(model);
    const int n = network.num_states();
    std::vector<double> atol =
        opt.atol.empty() ? default_absolute_tolerances(model, opt.rtol) : opt.atol;
    if (static_cast<int>(atol.size()) != n)
        invalid("simulate: atol must have " + std::to_string(n) + " entries (one per state), got " +
                std::to_string(atol.size()));
    for (size_t i = 0; i < atol.size(); ++i)
        require_positive(atol[i], "atol", "simulate, state " + std::to_string(i));
    std::vector<double> y0 =
        opt.initial_state.empty() ? network.initial_state(opt.t0) : opt.initial_state;
    if (static_cast<int>(y0.size()) != n)
        invalid("simulate: initial_state must have " + std::to_string(n) + " entries, got " +
                std::to_string(y0.size()));
    for (size_t i = 0; i < y0.size(); ++i)
        require_finite(y0[i], "initial_state", "simulate, state " + std::to_string(i));
    const double max_step = opt.max_step > 0.0 ? opt.max_step : default_max_step(model);
    // The default cap keeps a contact (about half the fastest period long) from fitting
    // inside one step. It is needed only near a switching surface: in free flight the
    // cap may grow to half the time the nearest gap could close in, re-evaluated after
    // every step, at most kCapGrowth times the fixed cap. A cap the caller set stays fixed.
    constexpr double kCapGrowth = 50.0;
    const bool adaptive_cap = !(opt.max_step > 0.0) && std::isfinite(max_step);

    Solution sol;
    for (const Dof& d : model.dofs()) {
        sol.dof_names.push_back(d.name);
        sol.prescribed.push_back(d.prescribed);
    }
    for (const ElementPtr& e : model.elements()) sol.element_names.push_back(e->name());
    sol.allocate(samples, network.num_dofs(), network.num_elements());
    sol.exact_rms = opt.exact_rms;

    const int n_roots = network.num_surfaces();
    std::vector<int> crossing(n_roots, 0);
    // Surfaces zero at the last (re)start with no departure decided yet (at rest).
    std::vector<int> undecided;
    network.start_modes(opt.t0, y0.data(), crossing.data(), nullptr, &undecided);
    network.project_stuck(opt.t0, y0.data());  // an element stuck from the start: rate 0
    network.record(opt.t0, y0.data(), sol, 0);
    sol.filled = 1;
    sol.t_reached = opt.t0;
    sol.final_state = y0;
    if (samples == 1) return sol;

    Callbacks cb;
    cb.network = &network;
    const int lmm = opt.method == Method::bdf ? CV_BDF : CV_ADAMS;
    std::unique_ptr<CvodeHandles> owned;
    if (t_reusable && t_reusable->ready && t_reusable->size == n && t_reusable->lmm == lmm)
        owned = std::move(t_reusable);
    else
        owned = std::make_unique<CvodeHandles>();
    // Back to this thread's slot when the run ends, however it ends (a half-built
    // instance is not ready and is freed instead).
    struct GiveBack {
        std::unique_ptr<CvodeHandles>& handles;
        ~GiveBack() {
            if (handles && handles->ready) t_reusable = std::move(handles);
        }
    } give_back{owned};
    CvodeHandles& h = *owned;
    if (!h.ready) {
        h.y = N_VNew_Serial(n, h.context);
        h.work = N_VNew_Serial(n, h.context);
        h.quad = N_VNew_Serial(n, h.context);
        if (!h.y || !h.work || !h.quad) throw std::bad_alloc();
        // Fused vector operations (CVODE's clones inherit them): a linear combination,
        // as in every dense-output call, is one loop instead of one call per term.
        for (N_Vector v : {h.y, h.work, h.quad}) N_VEnableFusedOps_Serial(v, SUNTRUE);
        std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(h.y));
        h.memory = CVodeCreate(lmm, h.context);
        if (!h.memory) throw std::bad_alloc();
#if SUNDIALS_VERSION_MAJOR < 7
        check_setup(CVodeSetErrHandlerFn(h.memory, error_handler, &cb), "CVodeSetErrHandlerFn");
#endif
        check_setup(CVodeInit(h.memory, rhs, opt.t0, h.y), "CVodeInit");
        h.matrix = SUNDenseMatrix(n, n, h.context);
        h.linear_solver = SUNLinSol_Dense(h.y, h.matrix, h.context);
        if (!h.matrix || !h.linear_solver) throw std::bad_alloc();
        check_setup(CVodeSetLinearSolver(h.memory, h.linear_solver, h.matrix),
                    "CVodeSetLinearSolver");
        check_setup(CVodeSetJacFn(h.memory, jacobian), "CVodeSetJacFn");
        check_setup(CVodeSetNoInactiveRootWarn(h.memory), "CVodeSetNoInactiveRootWarn");
        h.size = n;
        h.lmm = lmm;
    } else {
        std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(h.y));
        check_setup(CVodeReInit(h.memory, opt.t0, h.y), "CVodeReInit");
    }
    // Everything a run sets, set for every run (a reused instance carries the last
    // run's values otherwise).
    std::copy(atol.begin(), atol.end(), N_VGetArrayPointer(h.work));
#if SUNDIALS_VERSION_MAJOR < 7
    check_setup(CVodeSetErrHandlerFn(h.memory, error_handler, &cb), "CVodeSetErrHandlerFn");
#endif
    check_setup(CVodeSVtolerances(h.memory, opt.rtol, h.work), "CVodeSVtolerances");
    check_setup(CVodeSetUserData(h.memory, &cb), "CVodeSetUserData");
    check_setup(CVodeSetInitStep(h.memory, 0.0), "CVodeSetInitStep");  // CVODE's estimate
    check_setup(CVodeSetMaxStep(h.memory, std::isfinite(max_step) ? max_step : 0.0),
                "CVodeSetMaxStep");  // 0: no cap
    check_setup(CVodeSetStopTime(h.memory, opt.t_end), "CVodeSetStopTime");
    check_setup(CVodeRootInit(h.memory, n_roots, n_roots > 0 ? roots : nullptr), "CVodeRootInit");
    h.ready = true;

    double current_cap = max_step;
    std::vector<double> rates(static_cast<size_t>(n), 0.0);
    // known_rates: y' at t if the RMS quadrature already has it, else null.
    auto update_cap = [&](double t, const double* state, bool have_dense_output,
                          const double* known_rates) {
        if (!adaptive_cap) return;
        // y' from the dense output (cheaper than the right-hand side); at the start and
        // after a re-initialization there is none yet: keep the fixed cap.
        if (!have_dense_output ||
            (!known_rates && CVodeGetDky(h.memory, t, 1, h.quad) != CV_SUCCESS)) {
            if (current_cap != max_step) {
                check_setup(CVodeSetMaxStep(h.memory, max_step), "CVodeSetMaxStep");
                current_cap = max_step;
            }
            return;
        }
        if (!known_rates) {
            std::copy(N_VGetArrayPointer(h.quad), N_VGetArrayPointer(h.quad) + n, rates.begin());
            known_rates = rates.data();
        }
        const double horizon = network.switching_horizon(t, state, known_rates);
        const double cap = std::clamp(0.5 * horizon, max_step, kCapGrowth * max_step);
        if (cap != current_cap) {
            check_setup(CVodeSetMaxStep(h.memory, cap), "CVodeSetMaxStep");
            current_cap = cap;
        }
    };
    update_cap(opt.t0, y0.data(), false, nullptr);

    SolverStats done;  // counters of CVODE runs closed by a re-initialization
    SquareIntegrals squares(network, h.memory, h.quad, opt.t0);
    GrazeCheck grazes(network, h.memory, h.work, n_roots);
    if (n_roots > 0) grazes.restart(opt.t0, y0.data());
    double* y = N_VGetArrayPointer(h.y);
    double* tmp = N_VGetArrayPointer(h.work);
    long k = 1;
    long next_poll = opt.interrupt_interval;
    std::deque<double> recent_events;  // times of the mode changes inside the guard window
    auto sample_time = [&](long i) {
        return i == samples - 1 ? opt.t_end : opt.t0 + static_cast<double>(i) * opt.dt;
    };
    auto fail = [&](int status, const std::string& flag, const std::string& message) {
        sol.status = status;
        sol.flag_name = flag;
        sol.message = message;
    };

    while (k < samples) {
        if (steps_so_far(h.memory, done) >= max_steps) {
            fail(kTooManySteps, "CV_TOO_MUCH_WORK",
                 "max_steps=" + std::to_string(max_steps) + " steps taken before t_end");
            break;
        }
        sunrealtype t_ret = 0.0;
        int flag = CVode(h.memory, opt.t_end, h.y, &t_ret, CV_ONE_STEP);
        bool grazed = false;
        if (cb.error) std::rethrow_exception(cb.error);
        if (flag < 0) {
            std::string message = cb.cvode_message;
            if (cb.non_finite) message += " (the model returned a non-finite value)";
            fail(flag, flag_name(flag), message);
            break;
        }
        // A crossing hidden inside the step: back up to it and handle it as a root.
        if (n_roots > 0 && flag != CV_ROOT_RETURN) {
            double t_root = 0.0;
            if (grazes.find(t_ret, y, &t_root, y, crossing.data())) {
                t_ret = t_root;
                flag = CV_ROOT_RETURN;
                grazed = true;
            }
        }
        if (cb.error) std::rethrow_exception(cb.error);
        if (opt.exact_rms) squares.sample_step(t_ret);
        while (k < samples && sample_time(k) <= t_ret) {
            const double tk = sample_time(k);
            if (CVodeGetDky(h.memory, tk, 0, h.work) != CV_SUCCESS)
                std::copy(y, y + n, tmp);  // tk == t_ret to rounding: y is the state there
            network.record(tk, tmp, sol, k);
            if (opt.exact_rms) {
                squares.advance_to(tk);
                squares.store(sol, k);
            }
            ++k;
        }
        if (opt.exact_rms) squares.advance_to(t_ret);
        sol.filled = k;
        sol.t_reached = t_ret;
        // A surface that started at zero at rest is watched here: CVODE reports no root
        // when it leaves zero, so its side is read at the end of the step it left in
        // (the state departs from rest, so the step's law differed by O(h^3) at most).
        bool restart = flag == CV_ROOT_RETURN;
        int changed = 0;
        if (!restart && !undecided.empty())
            restart = network.settle_undecided(t_ret, y, undecided, &sol.events, &changed);
        if (flag == CV_ROOT_RETURN) {
            if (!grazed)
                check_setup(CVodeGetRootInfo(h.memory, crossing.data()), "CVodeGetRootInfo");
            changed = network.start_modes(t_ret, y, crossing.data(), &sol.events, &undecided);
        }
        if (restart) {
            sol.stats.events += changed;
            for (int c = 0; c < changed; ++c) recent_events.push_back(t_ret);
            while (!recent_events.empty() && recent_events.front() < t_ret - opt.event_window)
                recent_events.pop_front();
            if (static_cast<long>(recent_events.size()) > opt.max_window_events) {
                const Event& last = sol.events.back();
                fail(kChattering, "CHATTERING",
                     std::to_string(recent_events.size()) + " events within " +
                         format_value(opt.event_window) + " s (last at element '" +
                         sol.element_names[last.element] + "'): the contact chatters or grazes");
                break;
            }
            // Re-initialize after every root, even one that changed no mode (a graze
            // whose other crossing fell inside a step): left alone, CVODE's restart check
            // stops with "root found at and very near t" when the surface sits at exactly
            // zero with zero slope; a fresh start deactivates such a root instead.
            // A stuck friction's rate exactly zero again (the root leaves it at the
            // tolerance): the constraint holds the acceleration only.
            network.project_stuck(t_ret, y);
            sunrealtype last_step = 0.0;
            CVodeGetLastStep(h.memory, &last_step);
            accumulate_stats(h.memory, done);
            ++done.reinitializations;
            check_setup(CVodeReInit(h.memory, t_ret, h.y), "CVodeReInit");
            grazes.restart(t_ret, y);
            // Restart at a tenth of the last step instead of CVODE's cautious estimate
            // (often ~1e-13 s right at a surface): fewer restart steps, and no noise-level
            // steps that could flip a fresh contact.
            if (last_step > 0.0)
                check_setup(CVodeSetInitStep(h.memory, 0.1 * last_step), "CVodeSetInitStep");
        }
        update_cap(t_ret, y, !restart, opt.exact_rms ? squares.end_rates() : nullptr);
        // Not after the last sample: a finished run stays finished.
        if (opt.interrupted && k < samples && steps_so_far(h.memory, done) >= next_poll) {
            next_poll += opt.interrupt_interval;
            if (opt.interrupted(t_ret)) {
                fail(kInterrupted, "INTERRUPTED", "interrupted at t=" + format_value(t_ret));
                break;
            }
        }
    }
    const long events = sol.stats.events;
    accumulate_stats(h.memory, done);
    sol.stats = done;
    sol.stats.events = events;
    sol.final_state.assign(y, y + n);
    return sol;
}

}  // namespace gearcore
