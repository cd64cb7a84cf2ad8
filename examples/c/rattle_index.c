/* The idle-rattle benchmark (gearcore.presets.rattle_benchmark in Python) built and
 * simulated through the C API, and its rattle index printed.
 *
 *   rattle_index_c [R1|R2] [t_end t_from t_to]     (default: R2 1 0.5 1, in s)
 *
 * Prints "rattle_index <value>" with %.10g: RMS(loose-gear acceleration) /
 * RMS(flywheel acceleration) over [t_from, t_to], both exact, the same number as
 * gearcore.metrics.rattle(...).rattle_index in Python. Progress goes to stderr, from
 * the poll callback of gearcore_simulate_polled (which could also stop the run). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gearcore/gearcore_c.h"

/* The unit constants of gearcore.units, written the same way so the model's numbers are
 * the same doubles as the Python preset's. */
static const double pi = 3.14159265358979323846;
#define DEG (pi / 180.0)        /* rad */
#define RPM (2.0 * pi / 60.0)   /* rad/s */
#define NM_PER_DEG (180.0 / pi) /* N m/rad per N m/deg */

/* Reports a failed call with its status and the library's message. */
static int check(int status, const char* what) {
    if (status != GEARCORE_OK)
        fprintf(stderr, "%s failed: %s: %s\n", what, gearcore_status_name(status),
                gearcore_last_error());
    return status;
}

/* Progress: one line on stderr per tenth of the run. */
typedef struct progress {
    double t_end;
    int tenths_shown;
} progress;

static int show_progress(double t_reached, void* user_data) {
    progress* p = (progress*)user_data;
    const int tenths = (int)(10.0 * t_reached / p->t_end);
    if (tenths > p->tenths_shown) {
        p->tenths_shown = tenths;
        fprintf(stderr, "progress %3d %% (t = %.3f s)\n", 10 * tenths, t_reached);
    }
    return 0; /* nonzero would stop the run (GEARCORE_INTERRUPTED, partial solution) */
}

static int build(gearcore_model* m, int r1) {
    const double clutch = r1 ? 0.2 : 15.44; /* N m/deg */
    const double omega = 800 * RPM;
    const double accel = 300.0;                    /* rad/s^2, order-2 flywheel accel. */
    const double r_input = 0.030, r_loose = 0.045; /* m, base radii */
    /* Prescribed flywheel: 800 rpm plus a position harmonic a/(2 omega)^2 at 2 omega. */
    const double harmonic[3] = {2 * omega, accel / ((2 * omega) * (2 * omega)), pi / 2};
    if (check(gearcore_model_add_inertia(m, "flywheel", 0.0707, NULL), "add_inertia") ||
        check(gearcore_model_add_inertia(m, "input", 0.0047, NULL), "add_inertia") ||
        check(gearcore_model_add_inertia(m, "loose", 5e-4, NULL), "add_inertia") ||
        check(gearcore_model_prescribe(m, "flywheel", 0.0, omega, 1, harmonic), "prescribe") ||
        check(gearcore_model_set_speed(m, "input", omega, 0.0, 0.0), "set_speed") ||
        check(gearcore_model_set_speed(m, "loose", omega * r_input / r_loose, 0.0, 0.0),
              "set_speed") ||
        check(gearcore_model_add_spring(m, "clutch", "flywheel", "input", clutch * NM_PER_DEG, 0.05,
                                        1.0, 1.0),
              "add_spring") ||
        check(gearcore_model_add_clearance(m, "mesh", "input", "loose", 2e8, r_loose * 0.18 * DEG,
                                           200.0, r_input, r_loose, GEARCORE_LAW_ELASTOBACKLASH),
              "add_clearance") ||
        check(gearcore_model_add_drag(m, "drag", "loose", NULL, 1e-4, 0.05, 0.5, 1.0, 1.0),
              "add_drag"))
        return 1;
    return 0;
}

int main(int argc, char** argv) {
    const char* which = argc > 1 ? argv[1] : "R2";
    const double t_end = argc > 2 ? atof(argv[2]) : 1.0;
    const double t_from = argc > 3 ? atof(argv[3]) : 0.5;
    const double t_to = argc > 4 ? atof(argv[4]) : t_end;
    gearcore_model* model = NULL;
    gearcore_solution* sol = NULL;
    gearcore_options options;
    gearcore_stats stats;
    progress shown;
    double ri = 0.0;
    int status;

    if (strcmp(which, "R1") != 0 && strcmp(which, "R2") != 0) {
        fprintf(stderr, "case must be R1 or R2, got %s\n", which);
        return 2;
    }
    if (check(gearcore_model_create(&model), "model_create")) return 1;
    if (build(model, strcmp(which, "R1") == 0)) {
        gearcore_model_free(model);
        return 2;
    }
    gearcore_options_init(&options); /* the defaults of gearcore.simulate */
    options.t_end = t_end;
    options.dt = 1e-4;
    shown.t_end = t_end;
    shown.tenths_shown = 0;
    status =
        check(gearcore_simulate_polled(model, &options, show_progress, &shown, &sol), "simulate");
    gearcore_model_free(model);
    if (status == GEARCORE_OK)
        status = check(gearcore_solution_rattle_index(sol, "loose", "flywheel", t_from, t_to, &ri),
                       "rattle_index");
    if (status == GEARCORE_OK) status = check(gearcore_solution_stats(sol, &stats), "stats");
    if (status == GEARCORE_OK) {
        printf("%s over [%g, %g] s: %ld steps, %ld events\n", which, t_from, t_to, stats.steps,
               stats.events);
        printf("rattle_index %.10g\n", ri);
    }
    gearcore_solution_free(sol); /* also the partial solution of a failed run; NULL is fine */
    return status == GEARCORE_OK ? 0 : 1;
}
