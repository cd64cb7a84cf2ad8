"""The cost of fidelity (issue 25): geometric tooth ends against the lumped mesh.

The dual-idler rack (gc.presets.dual_idler_rack, rigid, constant-speed descent, the rack
study's 1.21 s run) with geometric tooth ends in all four meshes (tooth_contact=
"geometric": corner contact, the centre distance per rack tooth) against the lumped
meshes, on a perfect rack and with the study's +0.1 mm centre-distance step. Five
interleaved rounds; medians of the time per simulated second, and the ratio geometric /
lumped measured in the same round; the solver's steps and events of one run.
Correctness: a perfect rack's severity agrees between the meshes within 10 % (their
entries differ: the geometric pair takes its load over the corner's relief).

The 6-DOF gear pair (gc.presets.gear_pair_6dof, 1500 rpm, 20 N m), healthy and with a
20 µm pit over 40-60 % of a pinion tooth's path of contact, 0.5 s: the same medians and
ratios. Correctness: the mean mesh force carries the load (T / r_b2) within 3 % (the
shafts' slow torsional transient, 2 % damped, biases a 0.4 s mean by ~1 %).

    bash tools/dev.sh bench -k tooth_contact -s
"""

from __future__ import annotations

import statistics

import numpy as np

import gearcore as gc
from gearcore import gears
from gearcore.analysis.severity import vibration_severity
from gearcore.studies import rack_defects
from timing import interleaved

ROUNDS = 5


def _model(contact: str, step: float):
    pitch = gc.presets.dual_idler_geometry()["rack"].pitch
    errors = gears.RackErrors(pitch)
    if step:
        errors = errors.with_centre_distance_step(rack_defects.DEFECT_TOOTH, step)
    return gc.presets.dual_idler_rack(
        errors=errors, speed=rack_defects.SPEED, tooth_contact=contact
    )


def test_geometric_rack_mesh_against_the_lumped_one(record):
    t_end = rack_defects._run_time(False)
    cases = [(c, s) for s in (0.0, 0.1e-3) for c in ("lumped", "geometric")]
    models = {case: _model(*case) for case in cases}
    seconds, runs = interleaved(
        {
            case: lambda c=case: gc.simulate(models[c], t_end=t_end, dt=rack_defects.DT)
            for case in cases
        },
        ROUNDS,
    )
    times = {case: [t / t_end for t in v] for case, v in seconds.items()}
    severity = {
        case: vibration_severity(runs[case], ("housing_x", "housing_y"))["V_s"] for case in cases
    }
    perfect = severity[("geometric", 0.0)] / severity[("lumped", 0.0)]
    assert abs(perfect - 1.0) < 0.1, perfect
    print(f"\ndual-idler rack, rigid, {t_end} s per run, {ROUNDS} rounds (medians)")
    print("| rack | mesh | s per simulated s | geometric / lumped | steps | events | V_s mm/s |")
    print("|---|---|---|---|---|---|---|")
    for case in cases:
        contact, step = case
        lumped = times[("lumped", step)]
        ratio = statistics.median(g / lp for g, lp in zip(times[case], lumped))
        stats = runs[case].stats
        print(
            f"| {'+0.1 mm step' if step else 'perfect'} | {contact} | "
            f"{statistics.median(times[case]):.3f} | {ratio:.2f} | {stats['steps']} | "
            f"{len(runs[case].events)} | {severity[case]:.3f} |"
        )
        if contact == "geometric":
            lumped_case = ("lumped", step)
            record(
                f"tooth-contact: dual-idler rack, {'+0.1 mm step' if step else 'perfect'}",
                "geometric tooth ends",
                statistics.median(times[case]),
                "s per simulated s",
                baseline="lumped meshes",
                baseline_value=statistics.median(lumped),
                round_ratio_median=ratio,
                steps=stats["steps"],
                baseline_steps=runs[lumped_case].stats["steps"],
                events=len(runs[case].events),
                V_s={"geometric": severity[case], "lumped": severity[lumped_case]},
                rounds=ROUNDS,
                t_end=t_end,
            )


def test_geometric_gear_pair_against_the_lumped_one(record):
    t_end, dt = 0.5, 5e-5
    pit = gears.ToothDefect("pinion", 3, 2e-3, depth=20e-6, extent=(0.4, 0.6))
    cases = [(g, d) for d in ("healthy", "pit") for g in (False, True)]
    models = {
        case: gc.presets.gear_pair_6dof(
            geometric=case[0], defects=[pit] if case[1] == "pit" else []
        )
        for case in cases
    }
    seconds, runs = interleaved(
        {case: lambda c=case: gc.simulate(models[c], t_end=t_end, dt=dt) for case in cases},
        ROUNDS,
    )
    times = {case: [t / t_end for t in v] for case, v in seconds.items()}
    load = gc.presets.gear_pair.GEAR_PAIR_6DOF["load_torque"]
    print(f"\n6-DOF gear pair, 1500 rpm, {t_end} s per run, {ROUNDS} rounds (medians)")
    print("| tooth | mesh | s per simulated s | geometric / lumped | steps | mean force / load |")
    print("|---|---|---|---|---|---|")
    for case in cases:
        geometric, defect = case
        sol = runs[case]
        m = models[case]
        r_b2 = m.spec("mesh").pair.base_radii[1]
        late = sol.t > 0.1
        ratio_load = float(np.mean(sol.force("mesh")[late])) / (load / r_b2)
        assert abs(ratio_load - 1.0) < 0.03, (case, ratio_load)
        lumped = times[(False, defect)]
        ratio = statistics.median(g / lp for g, lp in zip(times[case], lumped))
        print(
            f"| {defect} | {'geometric' if geometric else 'lumped'} | "
            f"{statistics.median(times[case]):.3f} | {ratio:.2f} | {sol.stats['steps']} | "
            f"{ratio_load:.4f} |"
        )
        if geometric:
            record(
                f"tooth-contact: 6-DOF gear pair, {defect}",
                "geometric mesh",
                statistics.median(times[case]),
                "s per simulated s",
                baseline="lumped mesh",
                baseline_value=statistics.median(lumped),
                round_ratio_median=ratio,
                steps=sol.stats["steps"],
                baseline_steps=runs[(False, defect)].stats["steps"],
                mean_force_over_load=ratio_load,
                rounds=ROUNDS,
                t_end=t_end,
            )
