"""The performance anchor (DESIGN.md §5, issue 28): gearcore's benchmark equations as numba
``cfunc`` right-hand sides for numbalsoda's compiled LSODA and DOP853 — the fastest thing a
performance-minded Python user can pick today.

Not a benchmark file itself (bench/bench_peer.py runs it). Two right-hand sides, each
reading its parameters from numbalsoda's ``data`` array, so one compiled function serves
every variant of a sweep:

* :data:`rattle_rhs` — ``gc.presets.rattle_benchmark("R1"/"R2")``: y = [d_input, d_loose,
  v_input, v_loose] (deviations from the nominal motion), the prescribed flywheel's
  order-2 harmonic, clutch spring-damper, ElastoBacklash clearance on
  ``0.030 θ_input − 0.045 θ_loose`` (cpp/src/clearance.cpp: flank law), viscous + tanh
  Coulomb drag to ground on the loose gear (cpp/src/drag.cpp). The structure of
  ``gearcore.testing.rattle_rhs``, compiled.
* :data:`gear_pair_rhs` — ``gc.presets.gear_pair_6dof``: y = deviations of [motor, pinion,
  gear, load, pinion_y, gear_y] and their rates; shafts and bearings as spring-dampers,
  the motor's slope as viscous drag, the mesh (cpp/src/gear_mesh.cpp, lumped ISO
  rectangular wave) as the ElastoBacklash law on the pairs in contact, each pair of
  stiffness k_s and damping k_s c/k_mean, the phase the simulated pinion angle. The
  structure of bench/bench_gear_pair.py's ``scipy_rhs``, compiled.

The peer has what numbalsoda has: no event location (it steps over contact onsets and
stiffness jumps), no exact RMS, one scalar absolute tolerance. :func:`check_rattle_rhs` and
:func:`check_gear_pair_rhs` compare it with the independent Python references and with
gearcore's own model evaluation (the accelerations of a solution at t0, where the state is
the one set) to 1e-12.
"""

from __future__ import annotations

import ctypes
import math

import numba
import numpy as np
from numba import carray, cfunc, njit, prange
from numbalsoda import dop853, lsoda, lsoda_sig
from numbalsoda import solve_ivp as nb_solve_ivp

import gearcore as gc
from gearcore import presets, units

# -- R1 / R2 ------------------------------------------------------------------------------
# Parameter slots of the rattle rhs (numbalsoda's data array).
(W, AMP, J2, J4, KC, CC, K, C, HALF, R1, R2, W4N, DRAG_V, DRAG_C, DRAG_S) = range(15)
N_RATTLE = 15


def rattle_params(case: str, mesh_damping: float = 200.0) -> np.ndarray:
    """The parameters of ``rattle_benchmark(case)`` for :data:`rattle_rhs`, read from the
    preset module's constants like ``gearcore.testing.rattle_rhs`` (mesh damping variable:
    the sweep varies it)."""
    w = presets.RATTLE_SPEED
    p = np.empty(N_RATTLE)
    p[W] = w
    p[AMP] = presets.RATTLE_ACCEL / (2 * w) ** 2
    p[J2], p[J4] = 0.0047, 5e-4
    p[KC], p[CC] = presets.RATTLE_CLUTCH[case] * units.nm_per_deg, 0.05
    p[K], p[C] = 2e8, mesh_damping
    p[HALF] = 0.5 * presets.R_LOOSE * 0.18 * units.deg
    p[R1], p[R2] = presets.R_INPUT, presets.R_LOOSE
    p[W4N] = w * presets.R_INPUT / presets.R_LOOSE
    p[DRAG_V], p[DRAG_C], p[DRAG_S] = 1e-4, 0.05, 0.5
    return p


@njit(cache=True, inline="always")
def _elastobacklash(delta, rate, half, k, c):
    # cpp/src/clearance.cpp: the positive flank's law, mirrored for the negative one.
    if delta > half:
        fc, fd = k * (delta - half), c * rate
        return max(0.0, fc + min(fc, fd))
    if delta < -half:
        fc, fd = k * (delta + half), c * rate
        return min(0.0, fc + max(fc, fd))
    return 0.0


@njit(cache=True, inline="always")
def rattle_eval(t, y, dy, p):
    """dy = f(t, y) of the rattle case with parameters p (arrays of 4, 4 and 15)."""
    arg = 2.0 * p[W] * t + 0.5 * math.pi
    hf = p[AMP] * math.cos(arg)
    hv = -p[AMP] * 2.0 * p[W] * math.sin(arg)
    clutch = p[KC] * (hf - y[0]) + p[CC] * (hv - y[2])
    f = _elastobacklash(
        p[R1] * y[0] - p[R2] * y[1], p[R1] * y[2] - p[R2] * y[3], p[HALF], p[K], p[C]
    )
    w4 = p[W4N] + y[3]
    drag = p[DRAG_V] * w4 + p[DRAG_C] * math.tanh(w4 / p[DRAG_S])
    dy[0] = y[2]
    dy[1] = y[3]
    dy[2] = (clutch - p[R1] * f) / p[J2]
    dy[3] = (p[R2] * f - drag) / p[J4]


@cfunc(lsoda_sig, cache=True)
def rattle_rhs(t, u, du, p):
    rattle_eval(t, carray(u, 4), carray(du, 4), carray(p, N_RATTLE))


RATTLE_PTR = rattle_rhs.address


@njit(cache=True)
def rattle_stats(t, y, p, t_from):
    """Statistics of a rattle run from its samples (t, y: (n, 4) deviation states), over
    t >= t_from: [free-flight fraction, impacts per second (contact onsets on the grid),
    rms loose-gear acceleration, rms flywheel acceleration, rms loose speed deviation].
    The same function for every solver: gearcore's samples go through it too."""
    dy = np.empty(4)
    n_free = 0
    onsets = 0
    a4 = 0.0
    a1 = 0.0
    v4 = 0.0
    m = 0
    was = -1
    for i in range(t.size):
        if t[i] < t_from:
            continue
        rattle_eval(t[i], y[i], dy, p)
        free = abs(p[R1] * y[i, 0] - p[R2] * y[i, 1]) < p[HALF]
        if free:
            n_free += 1
        elif was == 1:
            onsets += 1
        was = 1 if free else 0
        a4 += dy[3] * dy[3]
        fly = -p[AMP] * (2.0 * p[W]) ** 2 * math.cos(2.0 * p[W] * t[i] + 0.5 * math.pi)
        a1 += fly * fly
        v4 += y[i, 3] * y[i, 3]
        m += 1
    span = t[-1] - t_from
    out = np.empty(5)
    out[0] = n_free / m
    out[1] = onsets / span
    out[2] = math.sqrt(a4 / m)
    out[3] = math.sqrt(a1 / m)
    out[4] = math.sqrt(v4 / m)
    return out


STAT_NAMES = ("free fraction", "impacts/s", "rms a_loose", "RI", "L_beta dB", "rms v_loose")


def rattle_summary(raw: np.ndarray) -> np.ndarray:
    """[free, impacts/s, rms a_loose, RI, L_beta, rms v_loose] from :func:`rattle_stats`'
    output: RI and L_beta through gearcore's own conversions (the same numbers for all)."""
    drag = 1e-4 * presets.RATTLE_SPEED * presets.R_INPUT / presets.R_LOOSE + 0.05 * math.tanh(
        presets.RATTLE_SPEED * presets.R_INPUT / presets.R_LOOSE / 0.5
    )
    gain = gc._core.rattle_gain(5e-4, presets.R_INPUT, drag, presets.R_LOOSE)
    level = gc._core.rattle_level(gain * raw[2])
    return np.array([raw[0], raw[1], raw[2], gc._core.rattle_index(raw[2], raw[3]), level, raw[4]])


@njit(parallel=True)  # no cache: it holds the cfunc's address
def rattle_sweep_prange(solver, params, t_eval, rtol, atol, t_from):
    """Every row of ``params`` (a variant) integrated by numbalsoda inside numba's
    ``prange`` (threads, numba.set_num_threads), statistics per variant.
    solver 0: LSODA, 1: DOP853."""
    n = params.shape[0]
    out = np.empty((n, 5))
    ok = np.empty(n, np.bool_)
    u0 = np.zeros(4)
    for i in prange(n):
        p = params[i].copy()
        if solver == 0:
            usol, success = lsoda(RATTLE_PTR, u0, t_eval, p, rtol, atol, 100000000)
        else:
            usol, success = dop853(RATTLE_PTR, u0, t_eval, p, rtol, atol, 100000000)
        ok[i] = success
        out[i] = rattle_stats(t_eval, usol, p, t_from)
    return out, ok


def rattle_variant(args):
    """One sweep variant in a worker process: (solver, params, t_eval, rtol, atol,
    t_from) -> statistics. Module-level so multiprocessing can send it."""
    solver, p, t_eval, rtol, atol, t_from = args
    usol, ok = integrate(RATTLE_PTR, np.zeros(4), t_eval, p, solver, rtol, atol)
    assert ok, f"{solver} failed"
    return rattle_stats(t_eval, usol, p, t_from)


# -- the 6-DOF gear pair ------------------------------------------------------------------
GEAR_DOFS = ("motor", "pinion", "gear", "load", "pinion_y", "gear_y")
(JM, JP, JG, JL, MP, MG, WM, WP, K1, C1, K2, C2, KB, CBP, CBG, RB1, RB2, KS, PERIOD, DOUBLE,
 CPK, GHALF, SLOPE, TM, TL) = range(25)  # fmt: skip
N_GEAR = 25


def gear_pair_params(model) -> np.ndarray:
    """:data:`gear_pair_rhs`' parameters of a ``gear_pair_6dof`` model, read from the
    model's recorded parameters (as bench/bench_gear_pair.py's scipy_rhs reads them)."""
    par = model.parameters
    mesh = par("mesh")
    assert not mesh["defects"], "the peer writes out the healthy mesh only"
    wave = mesh["stiffness"]
    p = np.empty(N_GEAR)
    p[JM : MG + 1] = [model.inertia(n) for n in GEAR_DOFS]
    p[WM], p[WP] = model.nominal_speed("motor"), model.nominal_speed("pinion")
    p[K1], p[C1] = par("shaft_1")["stiffness"], par("shaft_1")["damping"]
    p[K2], p[C2] = par("shaft_2")["stiffness"], par("shaft_2")["damping"]
    p[KB], p[CBP] = par("bearing_p")["stiffness"], par("bearing_p")["damping"]
    assert par("bearing_g")["stiffness"] == p[KB]
    p[CBG] = par("bearing_g")["damping"]
    p[RB1], p[RB2] = mesh["pair"].base_radii
    p[KS], p[PERIOD], p[DOUBLE] = wave.maximum, wave.period, wave.contact_ratio - 1.0
    p[CPK] = mesh["damping"] / wave.mean
    p[GHALF] = 0.5 * mesh["backlash"]
    p[SLOPE] = par("motor_slip")["viscous"]
    # The motor's torque at the nominal speed plus its slope term; the braking load.
    p[TM], p[TL] = model.spec("motor_torque").mean, model.spec("load_torque").mean
    return p


@njit(cache=True, inline="always")
def gear_pair_eval(t, y, dy, p):
    """dy = f(t, y) of the gear pair (y: 6 deviations, then their 6 rates)."""
    phi = p[WP] * t + y[1]
    frac = phi / p[PERIOD] - math.floor(phi / p[PERIOD])
    k = 2.0 * p[KS] if frac < p[DOUBLE] else p[KS]  # two pairs, then one
    delta = p[RB1] * y[1] - p[RB2] * y[2] + y[4] - y[5]
    rate = p[RB1] * y[7] - p[RB2] * y[8] + y[10] - y[11]
    # Each pair's law is homogeneous in (k, c = k c/k_mean): the pairs sum to k times it.
    f = k * _elastobacklash(delta, rate, p[GHALF], 1.0, p[CPK])
    s1 = p[K1] * (y[0] - y[1]) + p[C1] * (y[6] - y[7])
    s2 = p[K2] * (y[2] - y[3]) + p[C2] * (y[8] - y[9])
    motor = p[TM] - p[SLOPE] * (p[WM] + y[6])
    for i in range(6):
        dy[i] = y[6 + i]
    dy[6] = (motor - s1) / p[JM]
    dy[7] = (s1 - p[RB1] * f) / p[JP]
    dy[8] = (p[RB2] * f - s2) / p[JG]
    dy[9] = (s2 + p[TL]) / p[JL]
    dy[10] = (-p[KB] * y[4] - p[CBP] * y[10] - f) / p[MP]
    dy[11] = (-p[KB] * y[5] - p[CBG] * y[11] + f) / p[MG]


@cfunc(lsoda_sig, cache=True)
def gear_pair_rhs(t, u, du, p):
    gear_pair_eval(t, carray(u, 12), carray(du, 12), carray(p, N_GEAR))


GEAR_PTR = gear_pair_rhs.address


# -- solvers ------------------------------------------------------------------------------
SOLVERS = ("LSODA", "DOP853", "DOP853 capped")


def integrate(ptr, y0, t_eval, params, solver, rtol, atol, max_step=0.0, mxstep=100_000_000):
    """numbalsoda on [t_eval[0], t_eval[-1]], output at t_eval: (y (n, neq), success).
    "DOP853 capped" is numbalsoda's solve_ivp (DOP853 with max_step)."""
    y0 = np.ascontiguousarray(y0, dtype=float)
    if solver == "LSODA":
        return lsoda(ptr, y0, t_eval, params, rtol, atol, mxstep)
    if solver == "DOP853":
        return dop853(ptr, y0, t_eval, params, rtol, atol, mxstep)
    if solver == "DOP853 capped":
        span = np.array([t_eval[0], t_eval[-1]])
        r = nb_solve_ivp(
            ptr, span, y0, t_eval, "DOP853", 0, 0, params.ctypes.data, 0.0, max_step, rtol, atol
        )
        return np.ascontiguousarray(r.y), bool(r.success)
    raise ValueError(f"solver must be one of {SOLVERS}, got {solver!r}")


def call(rhs, t: float, y, params) -> np.ndarray:
    """The compiled cfunc itself (what numbalsoda calls), called once through ctypes."""
    y = np.ascontiguousarray(y, dtype=float)
    dy = np.empty_like(y)
    ptr = ctypes.POINTER(ctypes.c_double)
    rhs.ctypes(t, y.ctypes.data_as(ptr), dy.ctypes.data_as(ptr), params.ctypes.data_as(ptr))
    return dy


# -- the rhs checks -----------------------------------------------------------------------
def _relative(a, b, scale):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b)) / scale))


def gearcore_accelerations(model, t0: float, position, velocity):
    """gearcore's own right-hand side at (t0, state): the accelerations of a solution
    started there (Solution accelerations are evaluated from the model at each output
    point; the first is the initial state), and the deviation state gearcore integrates.
    The free DOFs in model order; position/velocity absolute."""
    m = model.copy()
    free = m.free_dofs
    for d, x, v in zip(free, position, velocity):
        m.set_initial(d, position=float(x), velocity=float(v))
    y = np.array(gc._core.initial_deviation_state(m._core, t0))
    sol = gc.simulate(m, t_end=t0 + 1e-6, dt=1e-6, t0=t0, exact_rms=False)
    acc = np.array([sol.acceleration(d)[0] for d in free])
    return y, acc


def _deflection(rng, half):
    """A mesh deflection in the gap or on either flank (penetration up to 2 um), a third
    each."""
    side = rng.integers(-1, 2)
    if side == 0:
        return rng.uniform(-0.99, 0.99) * half
    return side * (half + rng.uniform(0.0, 2e-6))


def check_rattle_rhs(case: str, n: int = 200, seed: int = 1) -> dict[str, float]:
    """The cfunc against gearcore.testing.rattle_rhs at random (t, y) (contact on either
    flank, in the gap, fast and slow) and against gearcore's model at random states.
    Returns the largest relative differences; the caller asserts them."""
    from gearcore.testing import rattle_rhs as reference

    rng = np.random.default_rng(seed)
    p = rattle_params(case)
    ref, w4n = reference(case)
    half = p[HALF]
    worst_py = 0.0
    for _ in range(n):
        t = rng.uniform(0.0, 2.0)
        d2 = rng.normal(0.0, 1e-2)
        delta = _deflection(rng, half)
        d4 = (p[R1] * d2 - delta) / p[R2]
        y = np.array([d2, d4, rng.normal(0.0, 2.0), rng.normal(0.0, 2.0)])
        got = call(rattle_rhs, t, y, p)
        want = np.array(ref(t, list(y)))
        scale = np.maximum(np.abs(want), 1e-300)
        worst_py = max(worst_py, _relative(got, want, scale))
    model = presets.rattle_benchmark(case)
    worst_gc = 0.0
    for _ in range(max(10, n // 10)):
        t0 = rng.uniform(0.0, 0.5)
        d2 = rng.normal(0.0, 1e-2)
        delta = _deflection(rng, half)
        d4 = (p[R1] * d2 - delta) / p[R2]
        v = rng.normal(0.0, 2.0, 2)
        w = presets.RATTLE_SPEED
        pos = [w * t0 + d2, p[W4N] * t0 + d4]
        y, acc = gearcore_accelerations(model, t0, pos, [w + v[0], w4n + v[1]])
        got = call(rattle_rhs, t0, y, p)
        worst_gc = max(worst_gc, _relative(got[2:], acc, np.abs(acc)))
    return {"vs gearcore.testing": worst_py, "vs gearcore's model": worst_gc}


def check_gear_pair_rhs(model, reference, n: int = 200, seed: int = 2) -> dict[str, float]:
    """The cfunc against ``reference`` (bench_gear_pair.scipy_rhs of the same model) at
    random (t, y) near the loaded equilibrium, in contact and out, and against gearcore's
    model at random states (away from the stiffness jumps, where rounding of the phase
    decides the pair count)."""
    rng = np.random.default_rng(seed)
    p = gear_pair_params(model)
    y_eq = np.array(gc._core.initial_deviation_state(model._core, 0.0))
    ref = reference(model)
    span = np.array([1e-4, 1e-4, 1e-4, 1e-4, 2e-6, 2e-6, 1.0, 1.0, 1.0, 1.0, 0.05, 0.05])

    def near_jump(t, y):
        phi = p[WP] * t + y[1]
        frac = phi / p[PERIOD] - math.floor(phi / p[PERIOD])
        return min(abs(frac - p[DOUBLE]), frac, 1.0 - frac) < 1e-6

    worst_py = 0.0
    for _ in range(n):
        t = rng.uniform(0.0, 0.2)
        y = y_eq + span * rng.normal(0.0, 1.0, 12)
        if near_jump(t, y):
            continue
        got = call(gear_pair_rhs, t, y, p)
        want = np.array(ref(t, list(y)))
        # Rates: relative to themselves; accelerations: to the largest force term.
        scale = np.maximum(np.abs(want), 1e-300)
        worst_py = max(worst_py, _relative(got, want, scale))
    worst_gc = 0.0
    speeds = np.array([model.nominal_speed(d) for d in GEAR_DOFS])
    done = 0
    while done < max(10, n // 10):
        t0 = rng.uniform(0.0, 0.05)
        y = y_eq + span * rng.normal(0.0, 1.0, 12)
        if near_jump(t0, y):
            continue
        y_gc, acc = gearcore_accelerations(model, t0, speeds * t0 + y[:6], speeds + y[6:])
        got = call(gear_pair_rhs, t0, y_gc, p)
        worst_gc = max(worst_gc, _relative(got[6:], acc, np.abs(acc)))
        done += 1
    return {"vs bench_gear_pair.scipy_rhs": worst_py, "vs gearcore's model": worst_gc}


def set_threads(n: int) -> None:
    numba.set_num_threads(n)
