"""The healthy 6-DOF gear pair (presets.gear_pair_6dof) against scipy.integrate.solve_ivp.

1 s at 3000 rpm (mesh frequency 1 kHz: 2000 stiffness events), output every 50 µs
(20 kHz). Work-precision: error = max |gear speed - reference| over [0, 1] s against a
gearcore run at rtol 1e-10; gearcore at several rtol (exact_rms=False, like scipy);
and with method="adams" (at this step cap nothing is stiff: Adams takes ~2.4x fewer
steps at rtol 1e-8, with Newton iterations; fixed-point iteration had doubled them);
solve_ivp (LSODA, BDF, Radau, RK45, DOP853) with a plain scalar-Python right-hand side
of the same equations (written out below, absolute pinion angle for the mesh phase, the
rectangular wave, ElastoBacklash on the summed pair stiffness), the same max_step,
stepping over the stiffness jumps (no events). Reports the speed-up at equal error.
About 12 minutes (scipy's Radau alone takes 7).

    bash tools/dev.sh bench -k gear_pair -s

Measured (2026-12-13, 2 shared cores): gearcore BDF (error rad/s, s) (7.0e-5, 1.45)
(1.4e-5, 1.99) (2.1e-6, 2.65) (3.0e-7, 3.67); Adams (1.2e-4, 1.25) (1.6e-5, 1.69)
(4.1e-6, 1.74) (5.7e-7, 2.25); best scipy at equal error (RK45, LSODA): BDF 12.4x, 13.2x,
10.2x; Adams 14.4x, 17.9x, 19.7x. An earlier run, with scipy ~30 % faster, gave BDF
7.0-9.1x. The restarts at the stiffness events are not what
costs: with every jump bridged instead (jump_threshold=10, no events) 0.2 s takes 117 500
steps against 110 469 with the events (rtol 1e-8, 2026-12-13); the step is set by the
accuracy of the lateral modes (the highest at 6.4 kHz), and CVODE's own vector and dense
linear algebra is ~57 % of the instructions at 12 states (callgrind).
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import gearcore as gc
from timing import median_time, timed

REPEATS = int(os.environ.get("GEARCORE_BENCH_REPEATS", "3"))
SPEED = 3000 * gc.units.rpm
T_END, DT = 1.0, 5e-5


def scipy_rhs(model):
    """The preset's equations in deviation coordinates, y = [d_m, d_p, d_g, d_l, d_yp,
    d_yg, v_m, v_p, v_g, v_l, v_yp, v_yg], from its recorded parameters."""
    par = model.parameters
    j = {n: model.inertia(n) for n in ("motor", "pinion", "gear", "load", "pinion_y", "gear_y")}
    w = {n: model.nominal_speed(n) for n in ("motor", "pinion", "gear", "load")}
    k1, c1 = par("shaft_1")["stiffness"], par("shaft_1")["damping"]
    k2, c2 = par("shaft_2")["stiffness"], par("shaft_2")["damping"]
    kb, cbp = par("bearing_p")["stiffness"], par("bearing_p")["damping"]
    cbg = par("bearing_g")["damping"]
    mesh = par("mesh")
    rb1, rb2 = mesh["pair"].base_radii
    wave = mesh["stiffness"]
    k_s, p, d = wave.maximum, wave.period, wave.contact_ratio - 1.0
    cc = mesh["damping"] / wave.mean
    half = 0.5 * mesh["backlash"]
    slope = par("motor_slip")["viscous"]
    t_motor = model.spec("motor_torque").mean
    t_load = model.spec("load_torque").mean

    def rhs(t, y):
        dm, dp, dg, dl, yp, yg, vm, vp, vg, vl, vyp, vyg = y
        phi = w["pinion"] * t + dp
        frac = phi / p - math.floor(phi / p)
        k = 2.0 * k_s if frac < d else k_s
        delta = rb1 * dp - rb2 * dg + yp - yg
        rate = rb1 * vp - rb2 * vg + vyp - vyg
        f = 0.0
        if delta > half:
            fc, fd = delta - half, cc * rate
            f = k * max(0.0, fc + min(fc, fd))
        elif delta < -half:
            fc, fd = delta + half, cc * rate
            f = k * min(0.0, fc + max(fc, fd))
        s1 = k1 * (dm - dp) + c1 * (vm - vp)
        s2 = k2 * (dg - dl) + c2 * (vg - vl)
        motor = t_motor - slope * (w["motor"] + vm)
        return [
            vm,
            vp,
            vg,
            vl,
            vyp,
            vyg,
            (motor - s1) / j["motor"],
            (s1 - rb1 * f) / j["pinion"],
            (rb2 * f - s2) / j["gear"],
            (s2 + t_load) / j["load"],
            (-kb * yp - cbp * vyp - f) / j["pinion_y"],
            (-kb * yg - cbg * vyg + f) / j["gear_y"],
        ]

    return rhs


def initial_deviation(model):
    """The deviation state gearcore starts from (the static equilibrium under the load)."""
    return list(gc._core.initial_deviation_state(model._core, 0.0))


def test_gear_pair_work_precision_against_solve_ivp(record):
    model = gc.presets.gear_pair_6dof(speed=SPEED)
    assert model.nominal_speed("pinion") * 20 / (2 * math.pi) == pytest.approx(1000.0)
    max_step = gc._core.default_max_step(model._core)
    # About 0.6 M steps per simulated second at rtol 1e-8 (the 6 kHz bearing and mesh
    # modes, excited at every stiffness jump) and several M at the reference's 1e-10:
    # more than the default budget of 5 M per simulated second.
    budget = 10**8
    reference = gc.simulate(
        model, t_end=T_END, dt=DT, rtol=1e-10, exact_rms=False, max_steps=budget
    )
    ref = reference.velocity("gear")
    assert np.all(reference.contact("mesh") == 1)
    w_g = model.nominal_speed("gear")

    def err(speed):
        return float(np.max(np.abs(speed - ref)))

    curves = {"gearcore": [], "gc adams": []}
    gc_rtols = {name: [] for name in curves}
    for rtol in (1e-5, 1e-6, 1e-7, 1e-8):
        for name, method in (("gearcore", "bdf"), ("gc adams", "adams")):
            t, sol = median_time(
                lambda: gc.simulate(
                    model,
                    t_end=T_END,
                    dt=DT,
                    rtol=rtol,
                    method=method,
                    exact_rms=False,
                    max_steps=budget,
                ),
                REPEATS,
            )
            curves[name].append((err(sol.velocity("gear")), t))
            gc_rtols[name].append(rtol)
    t_default, default = median_time(
        lambda: gc.simulate(model, t_end=T_END, dt=DT, rtol=1e-8, max_steps=budget), REPEATS
    )

    rhs = scipy_rhs(model)
    y0 = initial_deviation(model)
    t_eval = reference.t
    scipy_rtols = {
        "RK45": (1e-6, 1e-8),
        "DOP853": (1e-7, 1e-9),
        "LSODA": (1e-7, 1e-9),
        "BDF": (1e-6,),
        "Radau": (1e-6,),
    }
    for method, rtols in scipy_rtols.items():
        curves[method] = []
        for rtol in rtols:
            elapsed, s = timed(
                lambda: solve_ivp(
                    rhs,
                    (0, T_END),
                    y0,
                    method=method,
                    rtol=rtol,
                    atol=rtol * 1e-6,
                    max_step=max_step,
                    t_eval=t_eval,
                )
            )
            if s.success:
                curves[method].append((err(s.y[8] + w_g), elapsed))

    def time_at(curve, target):
        """Time at error `target`, log-log interpolation along a curve of 2+ points."""
        pts = sorted(curve)
        if len(pts) < 2:
            return None
        errs = np.log([q[0] for q in pts])
        times = np.log([q[1] for q in pts])
        if not (errs[0] <= math.log(target) <= errs[-1]):
            return None
        return float(np.exp(np.interp(math.log(target), errs, times)))

    print(
        f"\n6-DOF gear pair, 1 s at 1 kHz mesh frequency, max_step {max_step:.2e} s; "
        f"reference: {reference.stats['steps']} steps, "
        f"{reference.stats['reinitializations']} re-initializations"
    )
    print(
        f"  gearcore defaults (rtol 1e-8, exact RMS, adaptive cap): {t_default:.3f} s, "
        f"{default.stats['steps']} steps"
    )
    print("  work-precision (error rad/s, seconds):")
    for name, curve in curves.items():
        print(f"  {name:9s} " + "  ".join(f"({e:.1e}, {t:.3f})" for e, t in curve))
    print(
        "  at equal error (interpolated on the 2-point curves): gearcore time, best scipy "
        "time (method), speed-up"
    )
    scipy_curves = {n: c for n, c in curves.items() if not n.startswith("g")}
    found_at = []
    for label in ("gearcore", "gc adams"):
        for (e_gc, t_gc), rtol in zip(curves[label], gc_rtols[label]):
            found = [(time_at(c, e_gc), n) for n, c in scipy_curves.items()]
            found = [(t, n) for t, n in found if t is not None]
            if found:
                best, name = min(found)
                print(
                    f"  {label}, err {e_gc:.1e}: {t_gc:.3f} s vs {best:.3f} s ({name}) -> "
                    f"{best / t_gc:.1f}x"
                )
                found_at.append((label, e_gc, t_gc, rtol, best, name))
            else:
                print(f"  {label}, err {e_gc:.1e}: {t_gc:.3f} s; no scipy run reached it")
    # Correctness inside the benchmark: the engine converges to its reference and the
    # scipy runs to the same solution.
    assert curves["gearcore"][-1][0] < 1e-6 and curves["gc adams"][-1][0] < 1e-6
    assert min(e for c in scipy_curves.values() for e, _ in c) < 1e-6
    method = {"gearcore": "bdf", "gc adams": "adams"}
    for label, e_gc, t_gc, rtol, best, name in found_at:
        record(
            f"gear-pair: work-precision {method[label]} rtol {rtol:.0e}",
            f"gearcore simulate {method[label]} (exact_rms=False)",
            t_gc,
            baseline=f"best solve_ivp at equal error ({name}, interpolated)",
            baseline_value=best,
            error=e_gc,
            error_unit="rad/s",
            rtol=rtol,
            repeats=REPEATS,
            t_end=T_END,
            dt=DT,
            curves=curves,
        )
    record(
        "gear-pair: defaults rtol 1e-8",
        "gearcore simulate (defaults: exact RMS, adaptive cap)",
        t_default,
        rtol=1e-8,
        steps=default.stats["steps"],
        repeats=REPEATS,
    )
