// The performance floor: a bare, hand-written CVODE program for the rattle benchmark
// cases R1/R2 (gearcore.presets.rattle_benchmark), with nothing of gearcore in it.
//
// Same equations as the engine (deviation coordinates, ElastoBacklash contact, tanh
// drag), same CVODE options (BDF, Newton, dense linear solver, analytic Jacobian,
// rtol, per-state atol, max_step, stop time), the same events (two contact surfaces,
// re-initialization on a mode change) and the same dense output (CVodeGetDky on the
// uniform grid, with accelerations and forces evaluated at each sample).
//
//   rattle_floor CASE RTOL T_END DT MAX_STEP REPEATS [TRAJECTORY_FILE]
// prints: median_seconds steps events loose_speed_at_t_end
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

const double kPi = 3.14159265358979323846;
const double W = 800.0 * 2.0 * kPi / 60.0;             // flywheel speed, rad/s
const double A = 300.0 / ((2 * W) * (2 * W));          // position harmonic, rad
const double J2 = 0.0047, J4 = 5e-4;                   // kg m^2
const double CC = 0.05;                                // clutch damping, N m s/rad
const double K = 2e8, C = 200.0;                       // mesh contact, N/m, N s/m
const double R1 = 0.030, R2 = 0.045;                   // base radii, m
const double HALF = 0.5 * 0.045 * 0.18 * kPi / 180.0;  // half backlash, m
const double DV = 1e-4, DC = 0.05, DS = 0.5;           // drag
const double W4 = W * R1 / R2;                         // loose gear nominal speed

struct Case {
    double clutch;  // N m/rad
    int mode = 0;   // -1, 0, +1
};

struct Forces {
    double clutch, mesh, dmesh_ddelta, dmesh_drate, drag, ddrag_dw;
};

Forces forces(const Case& c, double t, const double* y) {
    const double d2 = y[0], d4 = y[1], v2 = y[2], v4 = y[3];
    const double arg = 2 * W * t + kPi / 2;
    const double hf = A * std::cos(arg), hv = -A * 2 * W * std::sin(arg);
    Forces f{};
    f.clutch = c.clutch * (d2 - hf) + CC * (v2 - hv);  // delta = q_input - q_flywheel... sign below
    const double dl = R1 * d2 - R2 * d4, rl = R1 * v2 - R2 * v4;
    if (c.mode != 0) {
        const double s = c.mode > 0 ? 1.0 : -1.0;
        const double p = s * dl - HALF, r = s * rl;
        const double fc = K * p, fd = C * r;
        double force = 0, dd = 0, dr = 0;
        if (fd < fc) {
            if (fc + fd > 0) {
                force = fc + fd;
                dd = K;
                dr = C;
            }
        } else if (fc > 0) {
            force = 2 * fc;
            dd = 2 * K;
        }
        f.mesh = s * force;
        f.dmesh_ddelta = dd;
        f.dmesh_drate = dr;
    }
    const double w4 = W4 + v4;
    const double th = std::tanh(w4 / DS);
    f.drag = DV * w4 + DC * th;
    f.ddrag_dw = DV + DC * (1 - th * th) / DS;
    return f;
}

void accelerations(const Case& c, double t, const double* y, double* acc, Forces* out) {
    const Forces f = forces(c, t, y);
    acc[0] = (-f.clutch - R1 * f.mesh) / J2;
    acc[1] = (R2 * f.mesh - f.drag) / J4;
    if (out) *out = f;
}

int rhs(sunrealtype t, N_Vector yv, N_Vector ydv, void* data) {
    const double* y = N_VGetArrayPointer(yv);
    double* yd = N_VGetArrayPointer(ydv);
    yd[0] = y[2];
    yd[1] = y[3];
    accelerations(*static_cast<Case*>(data), t, y, yd + 2, nullptr);
    return 0;
}

int jac(sunrealtype t, N_Vector yv, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector,
        N_Vector) {
    const Case& c = *static_cast<Case*>(data);
    const double* y = N_VGetArrayPointer(yv);
    const Forces f = forces(c, t, y);
    SUNMatZero(J);
    auto set = [&](int r, int col, double v) { SM_ELEMENT_D(J, r, col) = v; };
    set(0, 2, 1.0);
    set(1, 3, 1.0);
    // input: -(kc d2 + cc v2) - R1 f(delta), delta = R1 d2 - R2 d4
    set(2, 0, (-c.clutch - R1 * R1 * f.dmesh_ddelta) / J2);
    set(2, 1, (R1 * R2 * f.dmesh_ddelta) / J2);
    set(2, 2, (-CC - R1 * R1 * f.dmesh_drate) / J2);
    set(2, 3, (R1 * R2 * f.dmesh_drate) / J2);
    set(3, 0, (R2 * R1 * f.dmesh_ddelta) / J4);
    set(3, 1, (-R2 * R2 * f.dmesh_ddelta) / J4);
    set(3, 2, (R2 * R1 * f.dmesh_drate) / J4);
    set(3, 3, (-R2 * R2 * f.dmesh_drate - f.ddrag_dw) / J4);
    return 0;
}

int roots(sunrealtype, N_Vector yv, sunrealtype* g, void*) {
    const double* y = N_VGetArrayPointer(yv);
    const double dl = R1 * y[0] - R2 * y[1];
    g[0] = dl - HALF;
    g[1] = dl + HALF;
    return 0;
}

struct Result {
    double seconds;
    long steps, events;
    std::vector<double> loose_speed;
};

Result run(double clutch, double rtol, double t_end, double dt, double max_step) {
    const auto start = std::chrono::steady_clock::now();
    Case c{clutch, 0};
    SUNContext ctx;
    SUNContext_Create(nullptr, &ctx);
    const long samples = std::lround(t_end / dt) + 1;
    // Outputs as the engine keeps them: position, velocity, acceleration per DOF and
    // the element forces, per sample.
    std::vector<double> pos(3 * samples), vel(3 * samples), acc(3 * samples), frc(3 * samples);
    N_Vector y = N_VNew_Serial(4, ctx), tmp = N_VNew_Serial(4, ctx), atol = N_VNew_Serial(4, ctx);
    // Fused vector operations, as the engine: one loop per linear combination.
    for (N_Vector v : {y, tmp, atol}) N_VEnableFusedOps_Serial(v, SUNTRUE);
    double* yp = N_VGetArrayPointer(y);
    std::fill(yp, yp + 4, 0.0);
    // The engine's default atol: rtol * scale, position scale min(1e-6, backlash/|arm|),
    // velocity scale that times the DOF's local frequency at rest (contact closed).
    const double l2 = std::min(1e-6, 2 * HALF / R1), l4 = std::min(1e-6, 2 * HALF / R2);
    const double w2 = std::sqrt((clutch + R1 * R1 * K) / J2), w4 = std::sqrt(R2 * R2 * K / J4);
    double* at = N_VGetArrayPointer(atol);
    at[0] = rtol * l2;
    at[1] = rtol * l4;
    at[2] = rtol * l2 * std::max(w2, 1.0);
    at[3] = rtol * l4 * std::max(w4, 1.0);
    void* mem = CVodeCreate(CV_BDF, ctx);
    CVodeInit(mem, rhs, 0.0, y);
    CVodeSVtolerances(mem, rtol, atol);
    CVodeSetUserData(mem, &c);
    SUNMatrix matrix = SUNDenseMatrix(4, 4, ctx);
    SUNLinearSolver LS = SUNLinSol_Dense(y, matrix, ctx);
    CVodeSetLinearSolver(mem, LS, matrix);
    CVodeSetJacFn(mem, jac);
    CVodeSetMaxStep(mem, max_step);
    CVodeSetStopTime(mem, t_end);
    CVodeRootInit(mem, 2, roots);
    CVodeSetNoInactiveRootWarn(mem);

    auto record = [&](long k, double t, const double* s) {
        const double arg = 2 * W * t + kPi / 2;
        double a[2];
        Forces f;
        accelerations(c, t, s, a, &f);
        pos[k] = W * t + A * std::cos(arg);
        vel[k] = W - A * 2 * W * std::sin(arg);
        acc[k] = -A * 4 * W * W * std::cos(arg);
        pos[samples + k] = W * t + s[0];
        vel[samples + k] = W + s[2];
        acc[samples + k] = a[0];
        pos[2 * samples + k] = W4 * t + s[1];
        vel[2 * samples + k] = W4 + s[3];
        acc[2 * samples + k] = a[1];
        frc[k] = f.clutch;
        frc[samples + k] = f.mesh;
        frc[2 * samples + k] = f.drag;
    };
    record(0, 0.0, yp);
    long k = 1, steps = 0, events = 0, done_steps = 0;
    while (k < samples) {
        sunrealtype tret;
        const int flag = CVode(mem, t_end, y, &tret, CV_ONE_STEP);
        if (flag < 0) {
            std::fprintf(stderr, "CVode failed: %s at t=%g\n", CVodeGetReturnFlagName(flag), tret);
            std::exit(1);
        }
        while (k < samples && (k == samples - 1 ? t_end : k * dt) <= tret) {
            const double tk = k == samples - 1 ? t_end : k * dt;
            CVodeGetDky(mem, tk, 0, tmp);
            record(k, tk, N_VGetArrayPointer(tmp));
            ++k;
        }
        if (flag == CV_ROOT_RETURN) {
            int found[2];
            CVodeGetRootInfo(mem, found);
            const double dl = R1 * yp[0] - R2 * yp[1];
            int mode;
            if (found[0] > 0)
                mode = 1;
            else if (found[1] < 0)
                mode = -1;
            else if (found[0] < 0 || found[1] > 0)
                mode = 0;
            else
                mode = dl > HALF ? 1 : (dl < -HALF ? -1 : 0);
            if (mode != c.mode) {
                c.mode = mode;
                ++events;
                long n;
                CVodeGetNumSteps(mem, &n);
                done_steps += n;
                CVodeReInit(mem, tret, y);
            }
        }
    }
    CVodeGetNumSteps(mem, &steps);
    steps += done_steps;
    Result r;
    r.loose_speed.assign(vel.begin() + 2 * samples, vel.end());
    CVodeFree(&mem);
    SUNLinSolFree(LS);
    SUNMatDestroy(matrix);
    N_VDestroy(y);
    N_VDestroy(tmp);
    N_VDestroy(atol);
    SUNContext_Free(&ctx);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.steps = steps;
    r.events = events;
    return r;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 7) {
        std::fprintf(stderr, "usage: %s R1|R2 RTOL T_END DT MAX_STEP REPEATS [TRAJECTORY_FILE]\n",
                     argv[0]);
        return 2;
    }
    const double clutch = (std::strcmp(argv[1], "R1") == 0 ? 0.2 : 15.44) * 180.0 / kPi;
    const double rtol = std::atof(argv[2]), t_end = std::atof(argv[3]), dt = std::atof(argv[4]);
    const double max_step = std::atof(argv[5]);
    const int repeats = std::max(1, std::atoi(argv[6]));
    std::vector<double> times;
    Result last;
    for (int i = 0; i < repeats; ++i) {
        last = run(clutch, rtol, t_end, dt, max_step);
        times.push_back(last.seconds);
    }
    std::sort(times.begin(), times.end());
    if (argc > 7) {
        FILE* f = std::fopen(argv[7], "wb");
        std::fwrite(last.loose_speed.data(), sizeof(double), last.loose_speed.size(), f);
        std::fclose(f);
    }
    std::printf("%.9g %ld %ld %.17g\n", times[times.size() / 2], last.steps, last.events,
                last.loose_speed.back());
    return 0;
}
