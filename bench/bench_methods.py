"""BDF (the default) against Adams on every preset, at the defaults otherwise (rtol 1e-8,
exact RMS, adaptive step cap): time, steps and the RMS acceleration of one DOF.

With the default cap (an eighth of the fastest undamped period near a surface) no
undamped mode is stiff, and Adams' higher orders take fewer steps on most presets; its
steps cost more, so where it saves few (R1, neutral_rattle at 15 N m/deg) it gains
nothing. Measured 2026-12-13: R1 0.90x, R2 1.30x, neutral_rattle 0.2 1.84x, 15 1.00x,
dual_idler_rack 1.71x, gear_pair_6dof 1.51x. Medians of 3 runs per method, interleaved;
the RMS shows both reach the same answer (chaotic cases to their statistical spread,
the others to ~1e-6).

    .venv/bin/python -m pytest bench/bench_methods.py -s
"""

from __future__ import annotations

import gearcore as gc
from timing import race

CASES = {
    "rattle_benchmark R1": (lambda: gc.presets.rattle_benchmark("R1"), 1.0, 1e-4, "loose"),
    "rattle_benchmark R2": (lambda: gc.presets.rattle_benchmark("R2"), 0.5, 1e-4, "loose"),
    "neutral_rattle k=0.2": (
        lambda: gc.presets.neutral_rattle(clutch_stiffness=0.2),
        1.0,
        1e-4,
        "loose",
    ),
    "neutral_rattle k=15": (
        lambda: gc.presets.neutral_rattle(clutch_stiffness=15),
        1.0,
        1e-4,
        "loose",
    ),
    "dual_idler_rack": (lambda: gc.presets.dual_idler_rack(), 0.2, 1e-4, None),
    "gear_pair_6dof": (lambda: gc.presets.gear_pair_6dof(), 0.1, 5e-5, "gear"),
}


def test_bdf_against_adams_on_the_presets(record):
    print(
        f"\n  {'preset':22s} {'BDF s':>8s} {'steps':>7s} {'Adams s':>8s} {'steps':>7s} "
        f"{'speed-up':>8s}  RMS BDF / Adams"
    )
    for name, (build, t_end, dt, dof) in CASES.items():
        model = build()
        dof = dof or model.dofs[-1]
        med, sols = race(
            {
                method: lambda m=method: gc.simulate(model, t_end, dt, method=m)
                for method in ("bdf", "adams")
            },
            3,
        )
        rms = {k: s.rms(dof, window=(0.5 * t_end, t_end)) for k, s in sols.items()}
        print(
            f"  {name:22s} {med['bdf']:8.3f} {sols['bdf'].stats['steps']:7d} "
            f"{med['adams']:8.3f} {sols['adams'].stats['steps']:7d} "
            f"{med['bdf'] / med['adams']:7.2f}x  {rms['bdf']:.6g} / {rms['adams']:.6g} ({dof})"
        )
        assert abs(rms["adams"] / rms["bdf"] - 1) < 0.1  # statistics, for the chaotic cases
        record(
            f"methods: {name}",
            "gearcore adams",
            med["adams"],
            baseline="gearcore bdf (the default)",
            baseline_value=med["bdf"],
            t_end=t_end,
            dt=dt,
            rtol=1e-8,
            steps={k: s.stats["steps"] for k, s in sols.items()},
            rms={k: float(v) for k, v in rms.items()},
            dof=dof,
        )
