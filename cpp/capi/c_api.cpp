// The C API (gearcore/gearcore_c.h) over the C++ core. No physics here: every function
// checks its pointers and handles, translates C arrays into the core's types, calls
// gearcore::Model / gearcore::simulate and turns any exception into a status code and a
// thread-local message, since no C++ exception may unwind into a C caller.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <mutex>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_set>
#include <utility>
#include <vector>

#include "gearcore/elements/gear_mesh.hpp"
#include "gearcore/gearcore_c.h"
#include "gearcore/model.hpp"
#include "gearcore/rattle.hpp"
#include "gearcore/simulate.hpp"
#include "gearcore/window.hpp"
#include "validate.hpp"

struct gearcore_model {
    gearcore::Model model;
};

struct gearcore_solution {
    gearcore::Solution solution;
};

namespace {

// The message of the last failure on this thread. `fallback` takes over when even the
// message could not be stored (out of memory while reporting).
thread_local std::string last_message;
thread_local const char* fallback_message = nullptr;

// Live handles of one kind. Every call looks its handle up here before dereferencing
// it, so a stale, foreign or wrong-kind pointer is an error code instead of a crash.
class Registry {
public:
    void add(const void* p) {
        std::lock_guard<std::mutex> lock(mutex_);
        live_.insert(p);
    }
    bool remove(const void* p) {
        std::lock_guard<std::mutex> lock(mutex_);
        return live_.erase(p) == 1;
    }
    bool contains(const void* p) {
        std::lock_guard<std::mutex> lock(mutex_);
        return live_.count(p) == 1;
    }

private:
    std::mutex mutex_;
    std::unordered_set<const void*> live_;
};

// Function-local statics: constructed on first use (thread-safe), so no static
// initialization order issue with callers' own static constructors.
Registry& models() {
    static Registry registry;
    return registry;
}
Registry& solutions() {
    static Registry registry;
    return registry;
}

// A failure detected by this file, with its status code; caught at the boundary.
struct Failure {
    int code;
    std::string message;
};

[[noreturn]] void fail(int code, std::string message) { throw Failure{code, std::move(message)}; }

int report(int code, const char* function, const char* message) noexcept {
    try {
        last_message = std::string(function) + ": " + message;
        fallback_message = nullptr;
    } catch (...) {
        fallback_message = "gearcore: out of memory while reporting an error";
    }
    return code;
}

// Runs `body` and maps every exception to a status code: the one place where C++
// exceptions stop.
template <class Body>
int guarded(const char* function, Body&& body) noexcept {
    try {
        body();
        return GEARCORE_OK;
    } catch (const Failure& f) {
        return report(f.code, function, f.message.c_str());
    } catch (const std::invalid_argument& e) {
        return report(GEARCORE_ERROR_INVALID_ARGUMENT, function, e.what());
    } catch (const std::bad_alloc&) {
        return report(GEARCORE_ERROR_OUT_OF_MEMORY, function, "out of memory");
    } catch (const std::length_error&) {
        return report(GEARCORE_ERROR_OUT_OF_MEMORY, function, "out of memory (length error)");
    } catch (const std::exception& e) {
        return report(GEARCORE_ERROR_INTERNAL, function, e.what());
    } catch (...) {
        return report(GEARCORE_ERROR_INTERNAL, function, "unknown exception");
    }
}

void require_pointer(const void* p, const char* arg) {
    if (p == nullptr) fail(GEARCORE_ERROR_NULL_POINTER, std::string(arg) + " is NULL");
}

std::string pointer_text(const void* p) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%p", p);
    return buffer;
}

gearcore::Model& model_of(const gearcore_model* handle) {
    require_pointer(handle, "model");
    if (!models().contains(handle))
        fail(GEARCORE_ERROR_BAD_HANDLE, "model " + pointer_text(handle) +
                                            " is not a live gearcore_model (never created, "
                                            "already freed, or another kind of handle)");
    return const_cast<gearcore_model*>(handle)->model;
}

const gearcore::Solution& solution_of(const gearcore_solution* handle) {
    require_pointer(handle, "solution");
    if (!solutions().contains(handle))
        fail(GEARCORE_ERROR_BAD_HANDLE, "solution " + pointer_text(handle) +
                                            " is not a live gearcore_solution (never created, "
                                            "already freed, or another kind of handle)");
    return handle->solution;
}

std::string name(const char* s, const char* arg) {
    require_pointer(s, arg);
    return s;
}

// An element's second DOF: NULL or "" is ground.
std::string optional_name(const char* s) { return s == nullptr ? std::string() : std::string(s); }

void require_count(int n, const void* values, const char* count_arg, const char* values_arg) {
    if (n < 0)
        fail(GEARCORE_ERROR_INVALID_ARGUMENT,
             std::string(count_arg) + " must be >= 0, got " + std::to_string(n));
    if (n > 0) require_pointer(values, values_arg);
}

std::vector<gearcore::Harmonic> harmonics(int n, const double* triples, const char* count_arg,
                                          const char* values_arg) {
    require_count(n, triples, count_arg, values_arg);
    std::vector<gearcore::Harmonic> out(static_cast<size_t>(n));
    for (size_t k = 0; k < out.size(); ++k)
        out[k] = {triples[3 * k], triples[3 * k + 1], triples[3 * k + 2]};
    return out;
}

void check_law(int law) {
    if (law != GEARCORE_LAW_ELASTOBACKLASH && law != GEARCORE_LAW_KELVIN_VOIGT)
        fail(GEARCORE_ERROR_INVALID_ARGUMENT,
             "law must be GEARCORE_LAW_ELASTOBACKLASH (0) or GEARCORE_LAW_KELVIN_VOIGT (1), got " +
                 std::to_string(law));
}

std::vector<double> doubles(int n, const double* values, const char* count_arg,
                            const char* values_arg) {
    require_count(n, values, count_arg, values_arg);
    return std::vector<double>(values, values + n);
}

// One tooth pair's profile (a gear or rack mesh's mesh.n_segments, mesh.knots, ...): n
// pieces of 4 cubic coefficients on n + 1 knots.
gearcore::PairProfile pair_profile(int n_segments, const double* knots, const double* stiffness,
                                   const double* error) {
    if (n_segments < 1)
        fail(GEARCORE_ERROR_INVALID_ARGUMENT,
             "mesh.n_segments must be >= 1, got " + std::to_string(n_segments));
    require_pointer(knots, "mesh.knots");
    require_pointer(stiffness, "mesh.stiffness");
    const size_t n = static_cast<size_t>(n_segments);
    gearcore::PairProfile p;
    p.knots.assign(knots, knots + n + 1);
    p.stiffness.resize(n);
    p.error.resize(n, {0.0, 0.0, 0.0, 0.0});
    for (size_t i = 0; i < n; ++i)
        for (size_t c = 0; c < 4; ++c) {
            p.stiffness[i][c] = stiffness[4 * i + c];
            if (error) p.error[i][c] = error[4 * i + c];
        }
    return p;  // the values are checked by GearMesh
}

int law_code(gearcore::ContactLaw law) {
    return law == gearcore::ContactLaw::kelvin_voigt ? GEARCORE_LAW_KELVIN_VOIGT
                                                     : GEARCORE_LAW_ELASTOBACKLASH;
}

gearcore::ContactLaw contact_law(int law) {
    check_law(law);
    return law == GEARCORE_LAW_KELVIN_VOIGT ? gearcore::ContactLaw::kelvin_voigt
                                            : gearcore::ContactLaw::elastobacklash;
}

std::vector<gearcore::ClutchStage> stages(int n, const double* quadruples, const char* count_arg,
                                          const char* values_arg) {
    require_count(n, quadruples, count_arg, values_arg);
    std::vector<gearcore::ClutchStage> out(static_cast<size_t>(n));
    for (size_t k = 0; k < out.size(); ++k)
        out[k] = {quadruples[4 * k], quadruples[4 * k + 1], quadruples[4 * k + 2],
                  quadruples[4 * k + 3]};
    return out;
}

long index_in(const std::vector<std::string>& names, const std::string& wanted, const char* what) {
    const auto it = std::find(names.begin(), names.end(), wanted);
    if (it == names.end()) {
        std::string known;
        for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
        fail(GEARCORE_ERROR_INVALID_ARGUMENT, std::string("unknown ") + what + " '" + wanted +
                                                  "' (known: " + (known.empty() ? "none" : known) +
                                                  ")");
    }
    return static_cast<long>(it - names.begin());
}

// The samples of the window [t_from, t_to]: gearcore::sample_window, the rule of every
// window in gearcore (so the C API and Python give the same RMS to the last bit).
std::pair<long, long> window(const gearcore::Solution& sol, double t_from, double t_to) {
    const long n = sol.filled;
    if (n < 2) fail(GEARCORE_ERROR_INVALID_ARGUMENT, "the solution holds fewer than two samples");
    const double* t = sol.t.data();
    const gearcore::SampleWindow w =
        gearcore::sample_window([t](long i) { return t[i]; }, n, t_from, t_to);
    const std::string span =
        "window (" + gearcore::format_value(t_from) + ", " + gearcore::format_value(t_to) + ") s";
    if (w.status == gearcore::WindowStatus::outside)
        fail(GEARCORE_ERROR_INVALID_ARGUMENT,
             span + " must be increasing and inside the computed samples [" +
                 gearcore::format_value(t[0]) + ", " + gearcore::format_value(t[n - 1]) + "] s");
    if (w.status == gearcore::WindowStatus::too_few)
        fail(GEARCORE_ERROR_INVALID_ARGUMENT, span + " holds fewer than two samples");
    return {w.first, w.last};
}

double exact_rms(const gearcore::Solution& sol, const char* dof, double t_from, double t_to) {
    if (!sol.exact_rms)
        fail(GEARCORE_ERROR_INVALID_ARGUMENT,
             "the run was simulated with exact_rms = 0: no acceleration^2 integral");
    const long i = index_in(sol.dof_names, name(dof, "dof"), "DOF");
    const auto [i0, i1] = window(sol, t_from, t_to);
    return gearcore::exact_rms(sol, static_cast<int>(i), i0, i1);
}

static_assert(GEARCORE_FLAG_INTERRUPTED == gearcore::kInterrupted, "flag values");
static_assert(GEARCORE_FLAG_TOO_MUCH_WORK == gearcore::kTooManySteps, "flag values");
static_assert(GEARCORE_FLAG_CHATTERING == gearcore::kChattering, "flag values");

int simulate_model(const char* function, const gearcore_model* model,
                   const gearcore_options* options, gearcore_poll_fn poll, void* user_data,
                   gearcore_solution** out) {
    return guarded(function, [&] {
        require_pointer(out, "out");
        *out = nullptr;
        const gearcore::Model& m = model_of(model);
        require_pointer(options, "options");
        const gearcore_options& o = *options;

        gearcore::SimulationOptions opt;
        opt.t0 = o.t0;
        opt.t_end = o.t_end;
        opt.dt = o.dt;
        opt.rtol = o.rtol;
        if (!(std::isfinite(o.atol) && o.atol >= 0.0))
            fail(GEARCORE_ERROR_INVALID_ARGUMENT,
                 "options.atol must be 0 (per-state defaults) or a positive finite number, got " +
                     gearcore::format_value(o.atol));
        if (o.atol > 0.0) opt.atol.assign(2 * static_cast<size_t>(m.num_free()), o.atol);
        if (o.method != GEARCORE_METHOD_BDF && o.method != GEARCORE_METHOD_ADAMS)
            fail(GEARCORE_ERROR_INVALID_ARGUMENT,
                 "options.method must be GEARCORE_METHOD_BDF (0) or GEARCORE_METHOD_ADAMS (1), "
                 "got " +
                     std::to_string(o.method));
        opt.method =
            o.method == GEARCORE_METHOD_ADAMS ? gearcore::Method::adams : gearcore::Method::bdf;
        opt.max_step = o.max_step;
        opt.max_steps = o.max_steps;
        opt.exact_rms = o.exact_rms != 0;
        if (poll) opt.interrupted = [poll, user_data](double t) { return poll(t, user_data) != 0; };
        gearcore::require_positive(o.max_output_bytes, "options.max_output_bytes", "simulate");

        m.check_complete();
        // Refuse outputs beyond the budget before allocating them.
        const double samples =
            static_cast<double>(gearcore::output_samples(opt.t0, opt.t_end, opt.dt));
        const double per_sample =
            gearcore::output_bytes_per_sample(m.dofs().size(), m.elements().size());
        if (samples * per_sample > o.max_output_bytes)
            fail(GEARCORE_ERROR_INVALID_ARGUMENT,
                 "the output would need " + gearcore::format_value(samples * per_sample) +
                     " bytes (" + gearcore::format_value(samples) +
                     " samples), above options.max_output_bytes = " +
                     gearcore::format_value(o.max_output_bytes) + ": raise dt or shorten t_end");

        auto* handle = new gearcore_solution{gearcore::simulate(m, opt)};
        try {
            solutions().add(handle);
        } catch (...) {
            delete handle;
            throw;
        }
        *out = handle;
        const gearcore::Solution& sol = handle->solution;
        if (sol.status == gearcore::kInterrupted)
            fail(GEARCORE_INTERRUPTED, "stopped by the poll callback at t=" +
                                           gearcore::format_value(sol.t_reached) + " s");
        if (!sol.ok())
            fail(GEARCORE_ERROR_INTEGRATION,
                 "integration failed at t=" + gearcore::format_value(sol.t_reached) + " s (" +
                     sol.flag_name + "): " + sol.message);
    });
}

}  // namespace

extern "C" {

int gearcore_api_version(void) { return GEARCORE_C_API_VERSION; }

const char* gearcore_version(void) { return GEARCORE_VERSION; }

const char* gearcore_last_error(void) {
    return fallback_message != nullptr ? fallback_message : last_message.c_str();
}

const char* gearcore_status_name(int status) {
    switch (status) {
        case GEARCORE_OK:
            return "GEARCORE_OK";
        case GEARCORE_ERROR_NULL_POINTER:
            return "GEARCORE_ERROR_NULL_POINTER";
        case GEARCORE_ERROR_BAD_HANDLE:
            return "GEARCORE_ERROR_BAD_HANDLE";
        case GEARCORE_ERROR_INVALID_ARGUMENT:
            return "GEARCORE_ERROR_INVALID_ARGUMENT";
        case GEARCORE_ERROR_INTEGRATION:
            return "GEARCORE_ERROR_INTEGRATION";
        case GEARCORE_ERROR_OUT_OF_MEMORY:
            return "GEARCORE_ERROR_OUT_OF_MEMORY";
        case GEARCORE_ERROR_INTERNAL:
            return "GEARCORE_ERROR_INTERNAL";
        case GEARCORE_INTERRUPTED:
            return "GEARCORE_INTERRUPTED";
        default:
            return "unknown gearcore status";
    }
}

// -- model ----------------------------------------------------------------------------

int gearcore_model_create(gearcore_model** out) {
    return guarded(__func__, [&] {
        require_pointer(out, "out");
        auto* handle = new gearcore_model();
        try {
            models().add(handle);
        } catch (...) {
            delete handle;
            throw;
        }
        *out = handle;
    });
}

int gearcore_model_free(gearcore_model* model) {
    return guarded(__func__, [&] {
        if (model == nullptr) return;
        if (!models().remove(model))
            fail(GEARCORE_ERROR_BAD_HANDLE, "model " + pointer_text(model) +
                                                " is not a live gearcore_model (never created, "
                                                "already freed, or another kind of handle)");
        delete model;
    });
}

int gearcore_model_add_inertia(gearcore_model* model, const char* name_, double inertia,
                               int* index_out) {
    return guarded(__func__, [&] {
        const int i = model_of(model).add_inertia(name(name_, "name"), inertia);
        if (index_out != nullptr) *index_out = i;
    });
}

int gearcore_model_add_mass(gearcore_model* model, const char* name_, double mass, int* index_out) {
    return guarded(__func__, [&] {
        const int i = model_of(model).add_mass(name(name_, "name"), mass);
        if (index_out != nullptr) *index_out = i;
    });
}

int gearcore_model_prescribe(gearcore_model* model, const char* dof, double position, double speed,
                             int n_harmonics, const double* harmonics_) {
    return guarded(__func__, [&] {
        gearcore::Model& m = model_of(model);
        m.prescribe(name(dof, "dof"), position, speed,
                    harmonics(n_harmonics, harmonics_, "n_harmonics", "harmonics"));
    });
}

int gearcore_model_set_speed(gearcore_model* model, const char* dof, double speed,
                             double acceleration, double position) {
    return guarded(__func__, [&] {
        model_of(model).set_speed(name(dof, "dof"), speed, acceleration, position);
    });
}

int gearcore_model_set_initial(gearcore_model* model, const char* dof, int has_position,
                               double position, int has_velocity, double velocity) {
    return guarded(__func__, [&] {
        gearcore::Model& m = model_of(model);
        const std::string d = name(dof, "dof");
        // "Keep the other part": start from the current setting, override what is given.
        const gearcore::Dof& current = m.dofs()[static_cast<size_t>(m.dof_index(d))];
        std::optional<double> p = current.initial_position, v = current.initial_velocity;
        if (has_position) p = position;
        if (has_velocity) v = velocity;
        m.set_initial(d, p, v);
    });
}

int gearcore_model_add_spring(gearcore_model* model, const char* name_, const char* a,
                              const char* b, double stiffness, double damping, double arm_a,
                              double arm_b) {
    return guarded(__func__, [&] {
        model_of(model).add_spring(name(name_, "name"), name(a, "a"), optional_name(b), stiffness,
                                   damping, arm_a, arm_b);
    });
}

int gearcore_model_add_drag(gearcore_model* model, const char* name_, const char* a, const char* b,
                            double viscous, double coulomb, double coulomb_speed, double arm_a,
                            double arm_b) {
    return guarded(__func__, [&] {
        model_of(model).add_drag(name(name_, "name"), name(a, "a"), optional_name(b), viscous,
                                 coulomb, coulomb_speed, arm_a, arm_b);
    });
}

int gearcore_model_add_clearance(gearcore_model* model, const char* name_, const char* a,
                                 const char* b, double stiffness, double backlash, double damping,
                                 double arm_a, double arm_b, int law) {
    return guarded(__func__, [&] {
        gearcore::Model& m = model_of(model);
        const gearcore::ContactLaw contact = contact_law(law);
        m.add_clearance(name(name_, "name"), name(a, "a"), optional_name(b), stiffness, backlash,
                        damping, arm_a, arm_b, contact);
    });
}

int gearcore_model_add_clutch_damper(gearcore_model* model, const char* name_, const char* a,
                                     const char* b, int n_drive, const double* drive, int n_coast,
                                     const double* coast, double end_stop_stiffness,
                                     double friction_speed, double arm_a, double arm_b) {
    return guarded(__func__, [&] {
        gearcore::Model& m = model_of(model);
        m.add_clutch_damper(name(name_, "name"), name(a, "a"), optional_name(b),
                            stages(n_drive, drive, "n_drive", "drive"),
                            stages(n_coast, coast, "n_coast", "coast"), end_stop_stiffness,
                            friction_speed, arm_a, arm_b);
    });
}

int gearcore_gear_mesh_init(gearcore_gear_mesh* mesh) {
    return guarded(__func__, [&] {
        require_pointer(mesh, "mesh");
        const gearcore::GearMeshSpec d;  // the core's defaults, in one place
        *mesh = gearcore_gear_mesh{};
        mesh->backlash = d.backlash;
        mesh->damping = d.damping;
        mesh->law = law_code(d.law);
        mesh->phase_offset = d.phase_offset;
        mesh->face_width = d.face_width;
        mesh->error_in_damping = d.error_in_damping ? 1 : 0;
        mesh->jump_threshold = d.jump_threshold;
        mesh->jump_width = d.jump_width;
    });
}

int gearcore_model_add_gear_mesh(gearcore_model* model, const char* name_, const char* pinion,
                                 const char* gear, const char* lateral_pinion,
                                 const char* lateral_gear, const gearcore_gear_mesh* mesh) {
    return guarded(__func__, [&] {
        gearcore::Model& m = model_of(model);
        require_pointer(mesh, "mesh");
        const gearcore_gear_mesh& g = *mesh;
        gearcore::GearMeshSpec spec;
        spec.base_radius_pinion = g.base_radius_pinion;
        spec.base_radius_gear = g.base_radius_gear;
        spec.teeth_pinion = g.teeth_pinion;
        spec.teeth_gear = g.teeth_gear;
        spec.profile = pair_profile(g.n_segments, g.knots, g.stiffness, g.error);
        spec.backlash = g.backlash;
        spec.damping = g.damping;
        spec.law = contact_law(g.law);
        spec.phase_offset = g.phase_offset;
        spec.pinion_errors = doubles(g.n_pinion_errors, g.pinion_errors, "mesh.n_pinion_errors",
                                     "mesh.pinion_errors");
        spec.gear_errors =
            doubles(g.n_gear_errors, g.gear_errors, "mesh.n_gear_errors", "mesh.gear_errors");
        require_count(g.n_defects, g.defects, "mesh.n_defects", "mesh.defects");
        for (int k = 0; k < g.n_defects; ++k) {
            const gearcore_tooth_defect& d = g.defects[k];
            spec.defects.push_back(
                {d.on_gear != 0, d.tooth, d.width, d.k_unit, d.depth, d.start, d.end});
        }
        spec.face_width = g.face_width;
        spec.error_in_damping = g.error_in_damping != 0;
        spec.jump_threshold = g.jump_threshold;
        spec.jump_width = g.jump_width;
        spec.geometric = g.geometric != 0;
        spec.pressure_angle = g.pressure_angle;
        spec.contact_start = g.contact_start;
        m.add_gear_mesh(name(name_, "name"), name(pinion, "pinion"), name(gear, "gear"),
                        std::move(spec), optional_name(lateral_pinion),
                        optional_name(lateral_gear));
    });
}

int gearcore_rack_mesh_init(gearcore_rack_mesh* mesh) {
    return guarded(__func__, [&] {
        require_pointer(mesh, "mesh");
        const gearcore::RackMeshSpec d;  // the core's defaults, in one place
        *mesh = gearcore_rack_mesh{};
        mesh->base_radius = d.base_radius;
        mesh->pitch_radius = d.pitch_radius;
        mesh->teeth = d.teeth;
        mesh->pressure_angle = d.pressure_angle;
        mesh->rack_pitch = d.rack_pitch;
        mesh->pitch_point_phase = d.pitch_point_phase;
        mesh->face_width = d.face_width;
        mesh->backlash = d.backlash;
        mesh->damping = d.damping;
        mesh->law = law_code(d.law);
        mesh->phase_offset = d.phase_offset;
        mesh->rack_tooth = d.rack_tooth;
        mesh->error_in_damping = d.error_in_damping ? 1 : 0;
        mesh->jump_threshold = d.jump_threshold;
        mesh->jump_width = d.jump_width;
        mesh->max_teeth = d.max_teeth;
        mesh->geometric = d.geometric ? 1 : 0;
    });
}

int gearcore_model_add_rack_mesh(gearcore_model* model, const char* name_, const char* gear,
                                 const gearcore_rack_mesh* mesh) {
    return guarded(__func__, [&] {
        gearcore::Model& m = model_of(model);
        require_pointer(mesh, "mesh");
        const gearcore_rack_mesh& g = *mesh;
        gearcore::RackMeshSpec spec;
        spec.base_radius = g.base_radius;
        spec.pitch_radius = g.pitch_radius;
        spec.teeth = g.teeth;
        spec.pressure_angle = g.pressure_angle;
        spec.rack_pitch = g.rack_pitch;
        spec.pitch_point_phase = g.pitch_point_phase;
        spec.face_width = g.face_width;
        spec.profile = pair_profile(g.n_segments, g.knots, g.stiffness, g.error);
        spec.backlash = g.backlash;
        spec.damping = g.damping;
        spec.law = contact_law(g.law);
        spec.phase_offset = g.phase_offset;
        spec.rack_tooth = g.rack_tooth;
        spec.error_in_damping = g.error_in_damping != 0;
        spec.geometric = g.geometric != 0;
        spec.jump_threshold = g.jump_threshold;
        spec.jump_width = g.jump_width;
        require_count(g.n_pitch_deviations, g.pitch_deviations, "mesh.n_pitch_deviations",
                      "mesh.pitch_deviations");
        for (int k = 0; k < g.n_pitch_deviations; ++k)
            spec.pitch_deviations.push_back(
                {g.pitch_deviations[k].tooth, g.pitch_deviations[k].deviation});
        require_count(g.n_centre_steps, g.centre_steps, "mesh.n_centre_steps", "mesh.centre_steps");
        for (size_t k = 0; k < static_cast<size_t>(g.n_centre_steps); ++k)
            spec.centre_steps.push_back({g.centre_steps[2 * k], g.centre_steps[2 * k + 1]});
        require_count(g.n_centre_drifts, g.centre_drifts, "mesh.n_centre_drifts",
                      "mesh.centre_drifts");
        for (size_t k = 0; k < static_cast<size_t>(g.n_centre_drifts); ++k)
            spec.centre_drifts.push_back(
                {g.centre_drifts[3 * k], g.centre_drifts[3 * k + 1], g.centre_drifts[3 * k + 2]});
        spec.rack = optional_name(g.rack);
        spec.carrier = optional_name(g.carrier);
        spec.normal = optional_name(g.normal);
        require_count(g.n_extra_terms, g.extra_terms, "mesh.n_extra_terms", "mesh.extra_terms");
        for (int k = 0; k < g.n_extra_terms; ++k) {
            const std::string at = "mesh.extra_terms[" + std::to_string(k) + "].dof";
            spec.extra_terms.emplace_back(name(g.extra_terms[k].dof, at.c_str()),
                                          g.extra_terms[k].coefficient);
        }
        spec.max_teeth = g.max_teeth;
        m.add_rack_mesh(name(name_, "name"), name(gear, "gear"), spec);
    });
}

int gearcore_model_add_load(gearcore_model* model, const char* name_, const char* dof, double mean,
                            int n_harmonics, const double* harmonics_) {
    return guarded(__func__, [&] {
        gearcore::Model& m = model_of(model);
        m.add_load(name(name_, "name"), name(dof, "dof"), mean,
                   harmonics(n_harmonics, harmonics_, "n_harmonics", "harmonics"));
    });
}

int gearcore_model_add_angle_load(gearcore_model* model, const char* name_, const char* dof,
                                  const char* reference, double mean, int n_orders,
                                  const double* orders) {
    return guarded(__func__, [&] {
        gearcore::Model& m = model_of(model);
        require_count(n_orders, orders, "n_orders", "orders");
        std::vector<gearcore::EngineOrder> list(static_cast<size_t>(n_orders));
        for (size_t k = 0; k < list.size(); ++k)
            list[k] = {orders[3 * k], orders[3 * k + 1], orders[3 * k + 2]};
        m.add_angle_load(name(name_, "name"), name(dof, "dof"), name(reference, "reference"), mean,
                         list);
    });
}

int gearcore_model_num_dofs(const gearcore_model* model, int* out) {
    return guarded(__func__, [&] {
        const gearcore::Model& m = model_of(model);
        require_pointer(out, "out");
        *out = static_cast<int>(m.dofs().size());
    });
}

int gearcore_model_dof_index(const gearcore_model* model, const char* name_, int* out) {
    return guarded(__func__, [&] {
        const gearcore::Model& m = model_of(model);
        const int i = m.dof_index(name(name_, "name"));
        require_pointer(out, "out");
        *out = i;
    });
}

// -- simulation ---------------------------------------------------------------------------

int gearcore_options_init(gearcore_options* options) {
    return guarded(__func__, [&] {
        require_pointer(options, "options");
        const gearcore::SimulationOptions d;  // the core's defaults, in one place
        options->t0 = d.t0;
        options->t_end = d.t_end;
        options->dt = d.dt;
        options->rtol = d.rtol;
        options->atol = 0.0;
        options->max_step = d.max_step;
        options->max_steps = d.max_steps;
        options->method = GEARCORE_METHOD_BDF;
        options->exact_rms = d.exact_rms ? 1 : 0;
        options->max_output_bytes = 4e9;  // 4 GB of signals
    });
}

int gearcore_simulate(const gearcore_model* model, const gearcore_options* options,
                      gearcore_solution** out) {
    return simulate_model(__func__, model, options, nullptr, nullptr, out);
}

int gearcore_simulate_polled(const gearcore_model* model, const gearcore_options* options,
                             gearcore_poll_fn poll, void* user_data, gearcore_solution** out) {
    return simulate_model(__func__, model, options, poll, user_data, out);
}

int gearcore_solution_free(gearcore_solution* solution) {
    return guarded(__func__, [&] {
        if (solution == nullptr) return;
        if (!solutions().remove(solution))
            fail(GEARCORE_ERROR_BAD_HANDLE, "solution " + pointer_text(solution) +
                                                " is not a live gearcore_solution (never "
                                                "created, already freed, or another kind of "
                                                "handle)");
        delete solution;
    });
}

// -- outputs ------------------------------------------------------------------------------

int gearcore_solution_num_samples(const gearcore_solution* solution, long* out) {
    return guarded(__func__, [&] {
        const gearcore::Solution& sol = solution_of(solution);
        require_pointer(out, "out");
        *out = sol.filled;
    });
}

int gearcore_solution_times(const gearcore_solution* solution, const double** out) {
    return guarded(__func__, [&] {
        const gearcore::Solution& sol = solution_of(solution);
        require_pointer(out, "out");
        *out = sol.t.data();
    });
}

int gearcore_solution_signal(const gearcore_solution* solution, const char* dof, int quantity,
                             const double** out) {
    return guarded(__func__, [&] {
        const gearcore::Solution& sol = solution_of(solution);
        const long i = index_in(sol.dof_names, name(dof, "dof"), "DOF");
        require_pointer(out, "out");
        const std::vector<double>* data = nullptr;
        switch (quantity) {
            case GEARCORE_POSITION:
                data = &sol.position;
                break;
            case GEARCORE_VELOCITY:
                data = &sol.velocity;
                break;
            case GEARCORE_ACCELERATION:
                data = &sol.acceleration;
                break;
            case GEARCORE_REACTION:
                data = &sol.reaction;
                break;
            default:
                fail(GEARCORE_ERROR_INVALID_ARGUMENT,
                     "quantity must be GEARCORE_POSITION (0), GEARCORE_VELOCITY (1), "
                     "GEARCORE_ACCELERATION (2) or GEARCORE_REACTION (3), got " +
                         std::to_string(quantity));
        }
        *out = data->data() + i * sol.capacity;
    });
}

int gearcore_solution_force(const gearcore_solution* solution, const char* element,
                            const double** out) {
    return guarded(__func__, [&] {
        const gearcore::Solution& sol = solution_of(solution);
        const long i = index_in(sol.element_names, name(element, "element"), "element");
        require_pointer(out, "out");
        *out = sol.force.data() + i * sol.capacity;
    });
}

int gearcore_solution_rms(const gearcore_solution* solution, const char* dof, double t_from,
                          double t_to, double* out) {
    return guarded(__func__, [&] {
        const gearcore::Solution& sol = solution_of(solution);
        const double rms = exact_rms(sol, dof, t_from, t_to);
        require_pointer(out, "out");
        *out = rms;
    });
}

int gearcore_solution_rattle_index(const gearcore_solution* solution, const char* loose,
                                   const char* reference, double t_from, double t_to, double* out) {
    return guarded(__func__, [&] {
        const gearcore::Solution& sol = solution_of(solution);
        const double num = exact_rms(sol, loose, t_from, t_to);
        const double den = exact_rms(sol, reference, t_from, t_to);
        require_pointer(out, "out");
        *out = gearcore::rattle_index(num, den);
    });
}

int gearcore_solution_num_events(const gearcore_solution* solution, long* out) {
    return guarded(__func__, [&] {
        const gearcore::Solution& sol = solution_of(solution);
        require_pointer(out, "out");
        *out = static_cast<long>(sol.events.size());
    });
}

int gearcore_solution_event(const gearcore_solution* solution, long index, gearcore_event* out) {
    return guarded(__func__, [&] {
        const gearcore::Solution& sol = solution_of(solution);
        const auto n = static_cast<long>(sol.events.size());
        if (index < 0 || index >= n)
            fail(GEARCORE_ERROR_INVALID_ARGUMENT,
                 "index must lie in [0, " + std::to_string(n) + "), got " + std::to_string(index));
        require_pointer(out, "out");
        const gearcore::Event& e = sol.events[static_cast<size_t>(index)];
        out->t = e.t;
        out->element = e.element;
        out->from_mode = e.from_mode;
        out->to_mode = e.to_mode;
        out->rate = e.rate;
    });
}

int gearcore_solution_element_index(const gearcore_solution* solution, const char* element,
                                    int* out) {
    return guarded(__func__, [&] {
        const gearcore::Solution& sol = solution_of(solution);
        const long i = index_in(sol.element_names, name(element, "element"), "element");
        require_pointer(out, "out");
        *out = static_cast<int>(i);
    });
}

int gearcore_solution_stats(const gearcore_solution* solution, gearcore_stats* out) {
    return guarded(__func__, [&] {
        const gearcore::SolverStats& s = solution_of(solution).stats;
        require_pointer(out, "out");
        out->steps = s.steps;
        out->rhs_evals = s.rhs_evals;
        out->jac_evals = s.jac_evals;
        out->root_evals = s.root_evals;
        out->events = s.events;
        out->error_test_failures = s.error_test_failures;
        out->nonlinear_convergence_failures = s.nonlinear_convergence_failures;
        out->reinitializations = s.reinitializations;
    });
}

int gearcore_solution_status(const gearcore_solution* solution, int* flag, double* t_reached) {
    return guarded(__func__, [&] {
        const gearcore::Solution& sol = solution_of(solution);
        require_pointer(flag, "flag");
        require_pointer(t_reached, "t_reached");
        *flag = sol.status;
        *t_reached = sol.t_reached;
    });
}

}  // extern "C"
