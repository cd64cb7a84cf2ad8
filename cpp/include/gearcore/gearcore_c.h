/* gearcore C API, version 3: build a model, simulate it, read the signals.
 *
 * A small, stable C interface over the C++ core (gearcore/model.hpp, simulate.hpp) for
 * test-bench software, HIL rigs and other languages (anything with a C FFI). The header
 * is C89-clean and has no C++ in it; the library behind it is libgearcore_c, target
 * gearcore::c of the CMake package (find_package(gearcore CONFIG REQUIRED)).
 *
 * Conventions
 *  - SI units throughout: rad, m, s, kg m^2, kg, N m, N (as in the C++ core).
 *  - Every function returns an int status: GEARCORE_OK (0) or one of the error codes
 *    below; results come back through out-pointers, which must not be NULL. On an error
 *    the out-pointers are left unchanged (except gearcore_simulate and
 *    gearcore_simulate_polled, see there) and gearcore_last_error() describes it. No
 *    C++ exception crosses this interface.
 *  - Handles are opaque. A handle that was never created, was already freed, or is of
 *    the other kind is reported as GEARCORE_ERROR_BAD_HANDLE (the library keeps a
 *    registry of live handles and checks it before touching one). A freed handle whose
 *    address was reused by a new handle of the same kind cannot be told apart.
 *  - Threads: distinct handles may be used from different threads at once, and one
 *    model may be simulated by several threads at once; a handle must not be modified
 *    (add_*, free) while another thread uses it.
 *  - Names (DOFs, elements, loads) are NUL-terminated UTF-8 strings. An element's second
 *    DOF `b` may be NULL or "" for ground.
 *  - Harmonic lists are flat arrays of n triples (omega rad/s, amplitude, phase rad);
 *    the pointer may be NULL when n is 0.
 *
 * Stability: the functions, codes and structs of version 1 keep their signatures and
 * layouts; later versions add new functions (and new structs) instead of changing them.
 */
#ifndef GEARCORE_GEARCORE_C_H
#define GEARCORE_GEARCORE_C_H

#include <stddef.h>

#if defined(_WIN32)
#if defined(GEARCORE_C_BUILDING)
#define GEARCORE_C_API __declspec(dllexport)
#else
#define GEARCORE_C_API __declspec(dllimport)
#endif
#elif defined(__GNUC__)
#define GEARCORE_C_API __attribute__((visibility("default")))
#else
#define GEARCORE_C_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* 2: gearcore_simulate_polled, gear meshes; 3: rack meshes (gearcore_model_add_rack_mesh);
 * 4: geometric gear and rack meshes (gearcore_gear_mesh.geometric, pressure_angle,
 * contact_start; gearcore_rack_mesh.geometric), pits with a flank extent
 * (gearcore_tooth_defect.start, end) */
#define GEARCORE_C_API_VERSION 4

/* Status codes. */
#define GEARCORE_OK 0
#define GEARCORE_ERROR_NULL_POINTER 1     /* a required pointer argument is NULL */
#define GEARCORE_ERROR_BAD_HANDLE 2       /* not a live handle of the expected kind */
#define GEARCORE_ERROR_INVALID_ARGUMENT 3 /* a bad value, unknown name, incomplete model */
#define GEARCORE_ERROR_INTEGRATION 4      /* the solver failed; a partial solution exists */
#define GEARCORE_ERROR_OUT_OF_MEMORY 5
#define GEARCORE_ERROR_INTERNAL 6 /* an unexpected failure inside the library */
#define GEARCORE_INTERRUPTED                          \
    7 /* the poll callback stopped the run; a partial \
         solution exists (gearcore_simulate_polled) */

/* The run's flag (gearcore_solution_status) when gearcore itself stopped it; otherwise
 * CVODE's own flag (0 on success, negative on failure). */
#define GEARCORE_FLAG_INTERRUPTED (-1001)   /* the poll callback asked to stop */
#define GEARCORE_FLAG_TOO_MUCH_WORK (-1002) /* options.max_steps steps before t_end */
#define GEARCORE_FLAG_CHATTERING (-1004)    /* the chattering guard: too many events */

/* Integration methods (gearcore_options.method). */
#define GEARCORE_METHOD_BDF 0   /* stiff (default) */
#define GEARCORE_METHOD_ADAMS 1 /* Adams-Moulton, non-stiff */

/* Contact laws of a clearance (see gearcore/elements/clearance.hpp). */
#define GEARCORE_LAW_ELASTOBACKLASH 0 /* f = f_c + min(f_c, f_d), continuous at onset */
#define GEARCORE_LAW_KELVIN_VOIGT 1   /* f = max(0, f_c + f_d) */

/* Signals of a DOF (gearcore_solution_signal), absolute (nominal motion included). */
#define GEARCORE_POSITION 0     /* rad or m */
#define GEARCORE_VELOCITY 1     /* rad/s or m/s */
#define GEARCORE_ACCELERATION 2 /* rad/s^2 or m/s^2 */
#define GEARCORE_REACTION 3     /* N m or N imposing a prescribed motion; 0 if free */

typedef struct gearcore_model gearcore_model;
typedef struct gearcore_solution gearcore_solution;

/* Simulation options. Fill with gearcore_options_init, then change what you need. */
typedef struct gearcore_options {
    double t0;               /* s, start time (default 0) */
    double t_end;            /* s, end time (default 1) */
    double dt;               /* s, output interval; t_end - t0 a multiple of it (default 1e-4) */
    double rtol;             /* relative tolerance (default 1e-8) */
    double atol;             /* absolute tolerance of every state in SI units; 0 (default):
                                per-state defaults, rtol times each state's physical scale */
    double max_step;         /* s, fixed step cap; 0 (default): the adaptive contact-aware cap */
    long max_steps;          /* step budget; 0 (default): 5e6 per simulated second, at least 5e5 */
    int method;              /* GEARCORE_METHOD_BDF (default) or GEARCORE_METHOD_ADAMS */
    int exact_rms;           /* nonzero (default): integrate acceleration^2 along the steps, so
                                gearcore_solution_rms is exact whatever dt */
    double max_output_bytes; /* memory budget of the output arrays (default 4e9): a run
                                needing more is refused up front (a typo in dt) */
} gearcore_options;

/* Solver statistics of a run. */
typedef struct gearcore_stats {
    long steps;
    long rhs_evals;
    long jac_evals;
    long root_evals;
    long events;
    long error_test_failures;
    long nonlinear_convergence_failures;
    long reinitializations;
} gearcore_stats;

/* An element's mode change located by the solver. */
typedef struct gearcore_event {
    double t;      /* s */
    int element;   /* the element's index (gearcore_solution_element_index) */
    int from_mode; /* clearance: 0 free, +1 / -1 the flank in contact; clutch damper: stage */
    int to_mode;   /* an impact is a clearance event with to_mode != 0 */
    double rate;   /* the element's delta' at the event (the approach speed of an impact) */
} gearcore_event;

/* -- library ------------------------------------------------------------------------ */

/* GEARCORE_C_API_VERSION of the library actually loaded. */
GEARCORE_C_API int gearcore_api_version(void);
/* The package version, e.g. "0.1.0" (static storage). */
GEARCORE_C_API const char* gearcore_version(void);
/* The message of the most recent failed call on the calling thread ("" if none on this
 * thread yet); successful calls leave it unchanged. Valid until the next failing call
 * on the same thread. */
GEARCORE_C_API const char* gearcore_last_error(void);
/* A status code's name, e.g. "GEARCORE_ERROR_BAD_HANDLE" (static storage). */
GEARCORE_C_API const char* gearcore_status_name(int status);

/* -- model ---------------------------------------------------------------------------- */

GEARCORE_C_API int gearcore_model_create(gearcore_model** out);
/* Frees the model; NULL is allowed (no-op). Solutions of it stay valid. */
GEARCORE_C_API int gearcore_model_free(gearcore_model* model);

/* DOFs: a rotational inertia (kg m^2) or a translational mass (kg). index_out receives
 * the DOF's index (may be NULL when not wanted). */
GEARCORE_C_API int gearcore_model_add_inertia(gearcore_model* model, const char* name,
                                              double inertia, int* index_out);
GEARCORE_C_API int gearcore_model_add_mass(gearcore_model* model, const char* name, double mass,
                                           int* index_out);
/* Impose q(t) = position + speed t + sum A cos(omega t + phase) on a DOF. */
GEARCORE_C_API int gearcore_model_prescribe(gearcore_model* model, const char* dof, double position,
                                            double speed, int n_harmonics, const double* harmonics);
/* Nominal motion of a free DOF: position + speed t + acceleration t^2/2. The solver
 * integrates the deviation from it; the initial state stays on it unless set. */
GEARCORE_C_API int gearcore_model_set_speed(gearcore_model* model, const char* dof, double speed,
                                            double acceleration, double position);
/* Absolute initial position and/or velocity (has_position / has_velocity nonzero to
 * set that part; the other keeps its previous setting). */
GEARCORE_C_API int gearcore_model_set_initial(gearcore_model* model, const char* dof,
                                              int has_position, double position, int has_velocity,
                                              double velocity);

/* Elements on delta = arm_a q_a - arm_b q_b (b NULL or "": ground). */
/* Linear spring-damper f = stiffness delta + damping delta'. */
GEARCORE_C_API int gearcore_model_add_spring(gearcore_model* model, const char* name, const char* a,
                                             const char* b, double stiffness, double damping,
                                             double arm_a, double arm_b);
/* Drag f = viscous delta' + coulomb tanh(delta'/coulomb_speed). */
GEARCORE_C_API int gearcore_model_add_drag(gearcore_model* model, const char* name, const char* a,
                                           const char* b, double viscous, double coulomb,
                                           double coulomb_speed, double arm_a, double arm_b);
/* Backlash: free inside |delta| < backlash/2, a spring-damper on the penetration in
 * contact, never pulling; law GEARCORE_LAW_*. */
GEARCORE_C_API int gearcore_model_add_clearance(gearcore_model* model, const char* name,
                                                const char* a, const char* b, double stiffness,
                                                double backlash, double damping, double arm_a,
                                                double arm_b, int law);
/* Multi-stage clutch damper (see gearcore/elements/clutch_damper.hpp). drive: n_drive quadruples
 * (end_angle rad, stiffness N m/rad, friction N m, damping N m s/rad) from zero twist
 * outwards; coast likewise for negative twist, or n_coast 0 (coast may be NULL) for the
 * mirror image of drive. end_stop_stiffness N m/rad; friction_speed rad/s (the tanh
 * regularization speed of the friction, e.g. 1e-3). */
GEARCORE_C_API int gearcore_model_add_clutch_damper(gearcore_model* model, const char* name,
                                                    const char* a, const char* b, int n_drive,
                                                    const double* drive, int n_coast,
                                                    const double* coast, double end_stop_stiffness,
                                                    double friction_speed, double arm_a,
                                                    double arm_b);
/* A localized tooth defect (pit, spall) across `width` m of the face of one tooth. */
typedef struct gearcore_tooth_defect {
    int on_gear;   /* 0: a pinion tooth, nonzero: a gear tooth */
    int tooth;     /* its index (tooth 0 of each meets the other's tooth 0 at phase 0) */
    double width;  /* m, 0 < width <= face_width */
    double k_unit; /* N/m per m of face width lost; 0: the pair's stiffness / face_width */
    double depth;  /* m, added to the error of every pair the tooth is in (0: none) */
    double start;  /* the depth's extent on the flank, fractions of the path of contact */
    double end;    /* (0 <= start < end <= 1); start = end = 0: the whole contact */
} gearcore_tooth_defect;

/* A gear mesh (see gearcore/elements/gear_mesh.hpp): the tooth pairs in contact, each with its own
 * stiffness and error as functions of the mesh phase phi = theta_pinion + phase_offset
 * (the pinion's simulated angle), on delta = r_b1 theta_p - r_b2 theta_g + y_p - y_g.
 * Pair n starts contact at phi = n 2 pi / teeth_pinion. One pair's profile over its
 * contact, in local phase s (rad of pinion angle) from 0: n_segments cubic pieces on
 * knots[0..n_segments] (knots[0] = 0, increasing), piece i with coefficients
 * c0..c3 in u = s - knots[i] (4 per piece): `stiffness` (N/m, may jump at knots) and
 * `error` (m, continuous; NULL: zero). A rectangular-wave mesh of single-pair stiffness
 * k and contact ratio eps is one piece: knots {0, eps 2 pi / teeth_pinion}, stiffness
 * {k, 0, 0, 0}. Fill with gearcore_gear_mesh_init (the defaults), then set the fields. */
typedef struct gearcore_gear_mesh {
    double base_radius_pinion; /* m */
    double base_radius_gear;   /* m */
    int teeth_pinion;
    int teeth_gear;
    int n_segments;
    const double* knots;     /* n_segments + 1 */
    const double* stiffness; /* 4 n_segments */
    const double* error;     /* 4 n_segments, or NULL */
    double backlash;         /* m along the line of action, total (default 0) */
    double damping;          /* N s/m, mean mesh damping (default 0) */
    int law;                 /* GEARCORE_LAW_* (default ElastoBacklash) */
    double phase_offset;     /* rad of pinion angle (default 0) */
    int n_pinion_errors;     /* per-tooth errors, m (default none) */
    const double* pinion_errors;
    int n_gear_errors;
    const double* gear_errors;
    int n_defects; /* default none */
    const gearcore_tooth_defect* defects;
    double face_width;     /* m; needed with defects */
    int error_in_damping;  /* nonzero: the damping force acts on delta - error too */
    double jump_threshold; /* summed stiffness jumps below this fraction of the mean
                              stiffness are bridged, not events (default 0.05) */
    double jump_width;     /* fraction of a pitch a bridged jump is spread over (0.02) */
    int geometric;         /* nonzero: tooth ends from geometry (gearcore/elements/gear_mesh.hpp;
                              default 0, the lumped mesh), with: */
    double pressure_angle; /* rad, the working transverse pressure angle */
    double contact_start;  /* m, the start of contact on the line of action from the
                              pinion's base tangency point */
} gearcore_gear_mesh;

/* The defaults listed in gearcore_gear_mesh (radii, teeth and profile zero/NULL). */
GEARCORE_C_API int gearcore_gear_mesh_init(gearcore_gear_mesh* mesh);
/* Gear mesh between the rotational DOFs pinion and gear; lateral_pinion, lateral_gear:
 * translational DOFs along the drive line of action (NULL or "": none). The arrays are
 * copied. */
GEARCORE_C_API int gearcore_model_add_gear_mesh(gearcore_model* model, const char* name,
                                                const char* pinion, const char* gear,
                                                const char* lateral_pinion,
                                                const char* lateral_gear,
                                                const gearcore_gear_mesh* mesh);

/* Rack tooth `tooth`'s pitch deviation f_j, m: the pitch from tooth j - 1 to j grows by
 * it, so every later tooth moves with it (the tooth position error is cumulative). */
typedef struct gearcore_rack_pitch_deviation {
    long tooth;
    double deviation;
} gearcore_rack_pitch_deviation;

/* A further translational DOF of a mesh's deflection with its coefficient (m/m). */
typedef struct gearcore_mesh_term {
    const char* dof;
    double coefficient;
} gearcore_mesh_term;

/* A rack mesh (see gearcore/elements/rack_mesh.hpp): a gear (rotational DOF) meshing with a
 * straight rack, on delta = r_b theta - cos(alpha) (x_rack - x_carrier)
 * + sin(alpha) y_normal (+ extra terms), mesh phase phi = theta + phase_offset (the
 * gear's simulated angle). Pair n meets rack tooth rack_tooth - n and passes the pitch
 * point at phi = n 2 pi / teeth + pitch_point_phase, where the gear centre is at
 * xi = (rack_tooth - n) rack_pitch along the rack. The pair profile is given as in
 * gearcore_gear_mesh, in gear angle. The rack's errors along its length: pitch
 * deviations per tooth (pair n's error cos(alpha) P_j, P_j the cumulative position
 * error of its tooth) and the centre-distance deviation Delta a(xi) (steps and
 * smoothstep drifts; the backlash grows by 2 sin(alpha) Delta a at the gear centre's
 * position). rack, carrier, normal: translational DOFs (NULL or "": none). Fill with
 * gearcore_rack_mesh_init (the defaults), then set the fields. */
typedef struct gearcore_rack_mesh {
    double base_radius;       /* m, the gear's r_b = pitch_radius cos(pressure_angle) */
    double pitch_radius;      /* m, r: rolls on the rack's pitch line */
    int teeth;                /* z */
    double pressure_angle;    /* rad, the working (transverse) pressure angle alpha */
    double rack_pitch;        /* m, 2 pi pitch_radius / teeth */
    double pitch_point_phase; /* rad, s_P: a pair's local phase at the pitch point */
    double face_width;        /* m */
    int n_segments;           /* the pair profile, as gearcore_gear_mesh */
    const double* knots;
    const double* stiffness;
    const double* error;
    double backlash;        /* m along the line of action, total (default 0) */
    double damping;         /* N s/m, mean mesh damping (default 0) */
    int law;                /* GEARCORE_LAW_* (default ElastoBacklash) */
    double phase_offset;    /* rad of gear angle (default 0) */
    long rack_tooth;        /* the rack tooth of pair 0 (default 0) */
    int error_in_damping;   /* nonzero: the damping force acts on delta - error too */
    double jump_threshold;  /* as gearcore_gear_mesh (default 0.05) */
    double jump_width;      /* as gearcore_gear_mesh (default 0.02) */
    int n_pitch_deviations; /* default none; each tooth once */
    const gearcore_rack_pitch_deviation* pitch_deviations;
    int n_centre_steps;          /* default none */
    const double* centre_steps;  /* n pairs (position m, step m): Delta a grows by step
                                    from xi >= position on */
    int n_centre_drifts;         /* default none */
    const double* centre_drifts; /* n triples (start m, end m, change m): a smoothstep
                                    ramp of Delta a by change, end > start */
    const char* rack;            /* the rack's translation along its length (default NULL) */
    const char* carrier;         /* the gear centre's translation along the rack */
    const char* normal;          /* the gear centre's approach towards the rack */
    int n_extra_terms;           /* default none */
    const gearcore_mesh_term* extra_terms;
    long max_teeth; /* the widest span of deviated rack teeth (default 100000) */
    int geometric;  /* nonzero: tooth ends from geometry, the centre distance per rack
                       tooth (gearcore/elements/gear_mesh.hpp; default 0, the lumped mesh) */
} gearcore_rack_mesh;

/* The defaults listed in gearcore_rack_mesh (geometry and profile zero/NULL). */
GEARCORE_C_API int gearcore_rack_mesh_init(gearcore_rack_mesh* mesh);
/* Rack mesh of the rotational DOF gear; the arrays and names are copied. */
GEARCORE_C_API int gearcore_model_add_rack_mesh(gearcore_model* model, const char* name,
                                                const char* gear, const gearcore_rack_mesh* mesh);

/* Load on a free DOF: mean + sum A cos(omega t + phase), N m or N. */
GEARCORE_C_API int gearcore_model_add_load(gearcore_model* model, const char* name, const char* dof,
                                           double mean, int n_harmonics, const double* harmonics);
/* Crank-angle load: mean + sum A cos(order theta_ref + phase), with n_orders triples
 * (order per revolution, amplitude, phase rad) and theta_ref the absolute angle of the
 * rotational DOF `reference`. */
GEARCORE_C_API int gearcore_model_add_angle_load(gearcore_model* model, const char* name,
                                                 const char* dof, const char* reference,
                                                 double mean, int n_orders, const double* orders);

GEARCORE_C_API int gearcore_model_num_dofs(const gearcore_model* model, int* out);
GEARCORE_C_API int gearcore_model_dof_index(const gearcore_model* model, const char* name,
                                            int* out);

/* -- simulation ----------------------------------------------------------------------- */

/* The defaults listed in gearcore_options. */
GEARCORE_C_API int gearcore_options_init(gearcore_options* options);

/* Integrate the model with CVODE. On GEARCORE_OK *out is the solution. On
 * GEARCORE_ERROR_INTEGRATION *out is the partial solution up to the failure (free it
 * too) and the message names the CVODE flag and the time reached. On any other error
 * *out is set to NULL. The model may be freed or changed afterwards. */
GEARCORE_C_API int gearcore_simulate(const gearcore_model* model, const gearcore_options* options,
                                     gearcore_solution** out);
/* Called by gearcore_simulate_polled about every 200 solver steps, on the calling
 * thread, with the simulated time reached (s) and the caller's user_data: progress for
 * long runs, and cancellation. Return 0 to go on, nonzero to stop the run. It must not
 * change or free the model being simulated (the run reads it), and it is not called
 * once the last sample is computed. */
typedef int (*gearcore_poll_fn)(double t_reached, void* user_data);
/* gearcore_simulate with a poll callback (NULL: none, the same as gearcore_simulate). A
 * run the callback stops returns GEARCORE_INTERRUPTED with the partial solution in *out
 * (free it too; gearcore_solution_status gives GEARCORE_FLAG_INTERRUPTED and the time
 * reached; its samples end at the last output time before it). */
GEARCORE_C_API int gearcore_simulate_polled(const gearcore_model* model,
                                            const gearcore_options* options, gearcore_poll_fn poll,
                                            void* user_data, gearcore_solution** out);
/* Frees the solution (and every signal pointer obtained from it); NULL is allowed. */
GEARCORE_C_API int gearcore_solution_free(gearcore_solution* solution);

/* -- outputs -------------------------------------------------------------------------- */

/* Samples computed (fewer than requested after a failure). */
GEARCORE_C_API int gearcore_solution_num_samples(const gearcore_solution* solution, long* out);
/* Sample times, s: *out points to num_samples doubles owned by the solution. */
GEARCORE_C_API int gearcore_solution_times(const gearcore_solution* solution, const double** out);
/* One DOF's signal (GEARCORE_POSITION ... GEARCORE_REACTION): num_samples doubles owned
 * by the solution. */
GEARCORE_C_API int gearcore_solution_signal(const gearcore_solution* solution, const char* dof,
                                            int quantity, const double** out);
/* An element's force (N m or N per unit of its delta), num_samples doubles. */
GEARCORE_C_API int gearcore_solution_force(const gearcore_solution* solution, const char* element,
                                           const double** out);
/* Exact RMS of a DOF's acceleration over the window [t_from, t_to] s (edges at the
 * nearest samples, the window rule of gearcore/window.hpp), from the acceleration^2 integral over
 * the solver steps: impacts between samples count in full. Needs exact_rms. */
GEARCORE_C_API int gearcore_solution_rms(const gearcore_solution* solution, const char* dof,
                                         double t_from, double t_to, double* out);
/* Rattle index over the window: RMS(loose acceleration) / RMS(reference acceleration),
 * both exact as in gearcore_solution_rms (NaN when the reference does not accelerate). */
GEARCORE_C_API int gearcore_solution_rattle_index(const gearcore_solution* solution,
                                                  const char* loose, const char* reference,
                                                  double t_from, double t_to, double* out);
/* Located events, in time order: their number, and event `index` (0-based). */
GEARCORE_C_API int gearcore_solution_num_events(const gearcore_solution* solution, long* out);
GEARCORE_C_API int gearcore_solution_event(const gearcore_solution* solution, long index,
                                           gearcore_event* out);
/* The index of an element (gearcore_event.element) from its name. */
GEARCORE_C_API int gearcore_solution_element_index(const gearcore_solution* solution,
                                                   const char* element, int* out);
GEARCORE_C_API int gearcore_solution_stats(const gearcore_solution* solution, gearcore_stats* out);
/* The run's outcome: its flag (0 on success; GEARCORE_FLAG_* when gearcore stopped it,
 * else CVODE's negative flag) and the time reached, s. */
GEARCORE_C_API int gearcore_solution_status(const gearcore_solution* solution, int* flag,
                                            double* t_reached);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* GEARCORE_GEARCORE_C_H */
