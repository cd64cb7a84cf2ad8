"""Condition indicators of a synthetic gear signal with a growing tooth fault.

A 23-tooth gear at 20 Hz: mesh harmonics, noise, and a once-per-revolution impulse of
growing size. Time-synchronous averaging over 20 revolutions, then FM4 and NA4.

Run: python examples/gear_condition.py
"""

import numpy as np

import gearcore as gc

teeth, f_shaft, fs = 23, 20.0, 20_000.0
t = np.arange(0, 1.0, 1 / fs)
angle = 2 * np.pi * f_shaft * t
rng = np.random.default_rng(0)
history = []
for fault in (0.0, 0.5, 1.0, 2.0):
    x = np.cos(teeth * angle) + 0.3 * np.cos(2 * teeth * angle)
    x += fault * np.exp(-((((angle % (2 * np.pi)) - 1.0) / 0.02) ** 2))  # the damaged tooth
    x += 0.5 * rng.standard_normal(t.size)
    avg = gc.tsa.synchronous_average(x, t=t, angle=angle)
    parts = gc.tsa.decompose(avg, teeth)
    history.append(float(np.var(parts.residual)))
    fm4 = gc.indicators.fm4(parts.difference)
    na4 = gc.indicators.na4(parts.residual, history)
    print(
        f"fault {fault:3.1f}: raw kurtosis {gc.signal.kurtosis(x):4.2f}, "
        f"FM4 {fm4:5.2f}, NA4 {na4:5.2f}"
    )
