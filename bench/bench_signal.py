"""Signal statistics kernels against scipy / numpy on the same arrays.

* sizes 1e3, 1e5, 1e7 float64: gearcore.analysis.signal.kurtosis (one thread and default
  threads) and gearcore.analysis.signal.moments vs scipy.stats.kurtosis, a numpy two-pass
  (mean, then mean of d^4 / mean of d^2 squared) and numpy.sum (the memory-bandwidth
  floor). Targets: >= 10x scipy at 1e7, <= 3x numpy.sum, <= 5 us per call at 1e3.
* a batch of 1000 signals x 1e4 samples: 2 threads vs 1 thread, judged against what the
  machine gives two independent single-thread processes running at once (the real
  parallel capacity of a shared 2-core box). Target >= 1.8x, or the processes' figure.

    bash tools/dev.sh bench -k signal -s
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import scipy.stats

import gearcore as gc
from timing import median_time

REPEATS = int(os.environ.get("GEARCORE_BENCH_REPEATS", "7"))


def numpy_two_pass(x):
    d = x - x.mean()
    d2 = d * d
    return np.mean(d2 * d2) / np.mean(d2) ** 2


@pytest.mark.parametrize("n", [10**3, 10**5, 10**7])
def test_kurtosis_against_scipy_and_numpy(n, record):
    x = np.random.default_rng(0).standard_normal(n)
    inner = max(1, 20_000 // n)  # time small arrays in loops of calls
    reps = max(REPEATS, 3)

    def per_call(fn):
        return median_time(lambda: [fn() for _ in range(inner)], reps)[0] / inner

    rows = {
        "gearcore.kurtosis, 1 thread": per_call(lambda: gc.signal.kurtosis(x, threads=1)),
        "gearcore.kurtosis": per_call(lambda: gc.signal.kurtosis(x)),
        "gearcore.moments": per_call(lambda: gc.signal.moments(x)),
        "scipy.stats.kurtosis": per_call(lambda: scipy.stats.kurtosis(x, fisher=False)),
        "numpy two-pass": per_call(lambda: numpy_two_pass(x)),
        "numpy.sum": per_call(lambda: x.sum()),
    }
    assert gc.signal.kurtosis(x) == pytest.approx(scipy.stats.kurtosis(x, fisher=False), rel=1e-9)
    floor, sp = rows["numpy.sum"], rows["scipy.stats.kurtosis"]
    print(f"\nn = {n:.0e}: time per call, ratio to numpy.sum, speed-up over scipy")
    for name, t in rows.items():
        print(f"  {name:30s} {t * 1e6:10.1f} us  {t / floor:6.2f}x sum  {sp / t:7.1f}x scipy")
    info = dict(n=n, calls_per_sample=inner, repeats=reps)
    size = f"n=1e{round(np.log10(n))}"
    for name, t in rows.items():
        if name.startswith("gearcore"):
            record(
                f"signal: kurtosis {size}",
                name,
                t,
                baseline="scipy.stats.kurtosis",
                baseline_value=sp,
                **info,
            )
        if name.startswith("gearcore.kurtosis"):
            record(
                f"signal: kurtosis {size} vs the memory floor",
                name,
                t,
                baseline="numpy.sum",
                baseline_value=floor,
                **info,
            )
    record(
        f"signal: kurtosis {size}",
        "numpy two-pass",
        rows["numpy two-pass"],
        baseline="scipy.stats.kurtosis",
        baseline_value=sp,
        **info,
    )


_WORKER = textwrap.dedent("""
    import sys, time, numpy as np, gearcore as gc
    x = np.random.default_rng(1).standard_normal((1000, 10_000))
    gc.signal.kurtosis(x, threads=1)
    t = time.perf_counter()
    for _ in range(int(sys.argv[1])):
        gc.signal.kurtosis(x, threads=1)
    print(time.perf_counter() - t)
""")


def test_batch_threads_against_two_processes(record):
    x = np.random.default_rng(1).standard_normal((1000, 10_000))
    one = median_time(lambda: gc.signal.kurtosis(x, threads=1), REPEATS)[0]
    two = median_time(lambda: gc.signal.kurtosis(x, threads=2), REPEATS)[0]
    np.testing.assert_array_equal(
        gc.signal.kurtosis(x, threads=1), gc.signal.kurtosis(x, threads=2)
    )
    # Two independent processes doing the 1-thread batch at the same time: the speed-up
    # the machine allows (memory bandwidth, other tenants).
    loops = 10
    solo = float(
        subprocess.run(
            [sys.executable, "-c", _WORKER, str(loops)], check=True, capture_output=True, text=True
        ).stdout
    )
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", _WORKER, str(loops)], stdout=subprocess.PIPE, text=True
        )
        for _ in range(2)
    ]
    pair = max(float(p.communicate()[0]) for p in procs)
    capacity = 2 * solo / pair
    print(
        f"\nbatch 1000 x 1e4: 1 thread {one * 1e3:.1f} ms, 2 threads {two * 1e3:.1f} ms, "
        f"speed-up {one / two:.2f}x; two processes give {capacity:.2f}x "
        f"(threads reach {one / two / capacity:.0%} of it)"
    )
    record(
        "signal: kurtosis batch 1000 x 1e4",
        "gearcore.kurtosis, 2 threads",
        two,
        baseline="gearcore.kurtosis, 1 thread",
        baseline_value=one,
        two_processes_capacity=capacity,
        repeats=REPEATS,
    )
