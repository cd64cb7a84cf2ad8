"""The localized tooth defect study of Abd-elhalim et al. (*Dynamic Modeling of Vehicle Gearbox
for Early Detection of Localized Tooth Defect*).

A spall of growing width across the face of one pinion tooth of the 6-DOF gear pair
(:func:`gearcore.presets.gear_pair_6dof`): from healthy to 40 % of the face width. For
each width the pinion bearing's acceleration is simulated and reduced to the seed's
indicators (RMS, peak, crest factor, kurtosis) and to the condition indicators of its
time-synchronous average (FM4 of the difference signal, NA4 of the residual signal;
:mod:`gearcore.analysis.tsa`, :mod:`gearcore.analysis.indicators`). The report checks the seed's
conclusions — the acceleration's amplitude, crest factor and kurtosis rise with the
defect size, and kurtosis is the better indicator — against the numbers, which it
ships with; every verdict is computed from the table.

Choices (the seed states neither):

* the defect is a width of pinion tooth 0 (the pair's stiffness scaled by
  ``1 − width/b`` while that tooth is in contact, :class:`gearcore.gears.ToothDefect`);
* the signal is the pinion bearing's acceleration along the line of action
  (``pinion_y``), over whole pinion revolutions after ``settle`` revolutions;
* the TSA indicators are computed on the signal plus Gaussian measurement noise of
  ``noise`` × the healthy signal's RMS (seeded): a noise-free healthy gear leaves only
  solver error in the residual and difference signals, whose kurtosis means nothing.
  RMS, peak, crest factor and kurtosis are those of the simulated signal itself, as in
  the seed;
* the output is anti-aliased and sampled synchronously with the mesh (see ``dt``);
* the gear pair's response is periodic (one pinion revolution; the per-revolution
  spread of RMS, peak, crest factor and kurtosis is reported as ``revolution_spread``),
  so those four indicators are one number per design, exact to the solver's tolerance,
  and comparisons between them are deterministic. The randomness is the measurement
  noise: each width gets ``replicates`` independent noise realizations (one stream per
  width and replicate, ``SeedSequence(seed, spawn_key=(width index, replicate))``),
  and FM4, NA4 and the residual RMS are reported as mean [95 % CI] over them
  (:func:`gearcore.analysis.uncertainty.estimate`), their ratios to healthy with Fieller's
  interval for independent samples (:func:`gearcore.analysis.uncertainty.ratio`, unpaired: the
  healthy and the damaged gear's noise streams are independent, as two measurements);
* every width runs twice: with the preset's ISO rectangular-wave mesh stiffness and with
  a smooth one of the same mean (:func:`smooth_stiffness`), because the healthy signal's
  impulsiveness (the rectangular wave's jumps) decides which of crest factor and
  kurtosis reacts more to the defect.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from gearcore import gears
from gearcore.analysis import indicators, spectrum, tsa, uncertainty
from gearcore.analysis import signal as gs
from gearcore.presets.gear_pair import GEAR_PAIR_6DOF, defect, gear_pair_6dof
from gearcore.simulation.run import simulate

if TYPE_CHECKING:  # pragma: no cover
    import pandas

__all__ = [
    "DEFAULT_FRACTIONS",
    "SENSOR",
    "headline",
    "report",
    "smooth_stiffness",
    "run",
    "verdicts",
]

#: Default defect widths as fractions of the face width: healthy to severe.
DEFAULT_FRACTIONS = (0.0, 0.05, 0.1, 0.2, 0.3, 0.4)
#: The DOF whose acceleration is the measured signal (the pinion's bearing).
SENSOR = "pinion_y"
#: Indicators in the table, the figure and the verdicts (column: label).
INDICATORS = {
    "rms": "RMS",
    "peak": "peak",
    "crest_factor": "crest factor",
    "kurtosis": "kurtosis",
    "fm4": "FM4",
    "na4": "NA4",
}
#: Output computed this many times finer and low-passed to dt (anti-aliasing): the
#: acceleration jumps at every tooth-pair entry and exit and rings above the Nyquist
#: frequency, which plain samples alias into grid-dependent peaks and moments.
OVERSAMPLE = 4
#: A rise of an indicator by this fraction over healthy counts as a detection.
DETECTION_RISE = 0.10
#: Indicators computed on the signal plus measurement noise: an ensemble over the noise
#: realizations, reported as mean [95 % CI]. The others are of the noise-free periodic
#: response, one number per design.
NOISY = ("fm4", "na4", "residual_rms")


def _widths(widths: Any, face_width: float) -> list[float]:
    if widths is None:
        return [f * face_width for f in DEFAULT_FRACTIONS]
    if isinstance(widths, (str, bytes)) or not hasattr(widths, "__iter__"):
        raise ValueError(f"widths must be a list of defect widths in m, got {widths!r}")
    out = []
    for i, w in enumerate(widths):
        try:
            v = float(w)
        except (TypeError, ValueError):
            raise ValueError(f"widths[{i}] must be a number (m), got {w!r}") from None
        if not (math.isfinite(v) and 0.0 <= v < face_width):
            raise ValueError(
                f"widths[{i}] must lie in [0, face width = {face_width!r} m), got {w!r}"
            )
        out.append(v)
    if not out:
        raise ValueError("widths is empty: give at least one defect width (m)")
    if len(set(out)) != len(out):
        raise ValueError(f"widths has repeated values: {list(widths)!r}")
    if not any(v > 0 for v in out):
        raise ValueError(f"widths needs at least one defect width > 0 (m), got {list(widths)!r}")
    # The healthy gear is the reference every indicator is normalized to.
    return sorted(set(out) | {0.0})


def _revolution_times(t: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Times at which the pinion angle passes whole revolutions (linear interpolation)."""
    n = np.arange(math.ceil(angle[0] / (2 * math.pi)), math.floor(angle[-1] / (2 * math.pi)) + 1)
    return np.interp(2 * math.pi * n, angle, t)


def run(
    out: str | Path | None = None,
    *,
    widths: Sequence[float] | None = None,
    revolutions: int = 12,
    settle: int = 2,
    dt: float = 5e-5,
    noise: float = 0.02,
    seed: int = 0,
    replicates: int = 20,
    quick: bool = False,
    model: dict[str, Any] | None = None,
    smooth: bool = True,
    threads: int | None = None,
    progress: bool = True,
) -> pandas.DataFrame:
    """Simulate the 6-DOF gear pair with a pinion-tooth defect of each width; tabulate
    the indicators and write the study into ``out``.

    Parameters
    ----------
    out : path, optional
        Folder for ``defect_severity.csv``, ``defect_severity.md`` (the report, with the
        seed comparison), ``defect_ensemble.csv`` (one row per stiffness variant × width
        × noise replicate), ``defect_headline.md`` (the paragraph the README quotes,
        :func:`headline`) and the figures ``defect_time.png`` (acceleration per width),
        ``defect_spectra.png`` (mesh harmonics and shaft-rate sidebands marked),
        ``defect_indicators.png`` (indicators over width, normalized to healthy).
        ``None`` writes nothing.
    widths : list of float, optional
        Defect widths across the face, m, each in [0, face width); the healthy gear (0)
        is added if missing. Default: :data:`DEFAULT_FRACTIONS` of the face width
        (0, 5, 10, 20, 30, 40 %).
    revolutions : int
        Pinion revolutions recorded per width (the TSA averages them).
    settle : int
        Pinion revolutions simulated and discarded first, at least 1 (the start is the
        static equilibrium, so little transient is left after them).
    dt : float
        Output step, s: the measurement's sample interval. Default 5e-5 s (20 kHz): 40
        samples per mesh period, 800 per pinion revolution at 1500 rpm — sampling
        synchronous with the shaft, as an order-tracking acquisition does. The model's
        acceleration jumps at every tooth-pair entry and exit; on a grid not locked to
        the mesh, the TSA's interpolation error at those jumps differs from one mesh
        period to the next and lands at non-mesh orders (measured: healthy FM4 ≈ 20 at
        20.48 kHz, ≈ 2 here). The signal is anti-aliased (:data:`OVERSAMPLE`).
    noise : float
        Measurement noise for the TSA indicators, as a fraction of the healthy
        signal's RMS (>= 0).
    seed : int
        Seed of the noise: replicate r of width number k (in increasing order) draws
        from ``SeedSequence(seed, spawn_key=(k, r))``, the same for both stiffness
        variants and whatever ``replicates`` is.
    replicates : int
        Noise realizations per width (>= 1); FM4, NA4 and the residual RMS are their
        mean with a 95 % interval (none for one replicate).
    quick : bool
        A short run for tests: 3 recorded revolutions, 1 settling revolution.
    model : dict, optional
        Overrides of :func:`gearcore.presets.gear_pair_6dof`'s parameters (e.g.
        ``stiffness=`` a smooth :func:`gearcore.gears.mesh_table`, ``speed=``,
        ``load_torque=``), all but ``defects``, which the study sets.
    smooth : bool
        Also run every width with a smooth mesh stiffness (:func:`smooth_stiffness`:
        the same mean, no jumps in the sum) and report it beside the default
        rectangular wave: the healthy signal's impulsiveness decides which of crest
        factor and kurtosis reacts more (``df.attrs["smooth"]``, the report's last
        section, ``defect_severity_smooth.csv``).
    threads : int, optional
        Simulations run concurrently in threads (the GIL is released); default: all
        cores.
    progress : bool
        One line per finished simulation on stderr ("defect study: 3/12 simulations").

    Returns
    -------
    pandas.DataFrame
        One row per width: ``width_m``, ``width_pct`` (of the face), the indicators
        ``rms`` (m/s²), ``peak`` (m/s²), ``crest_factor``, ``kurtosis`` (of the
        simulated, anti-aliased samples), ``fm4``, ``na4`` (of its TSA with noise: the
        mean over the replicates, with ``<name>_ci_low``/``_ci_high``), each also as
        ``<name>_ratio`` to healthy (the ratio of the means; for FM4 and NA4 with
        ``_ratio_ci_low``/``_ratio_ci_high``, exactly 1 for healthy, the reference),
        ``residual_rms`` (m/s², RMS of the TSA's residual, mean with its interval),
        ``revolution_spread`` (the largest relative range of RMS, peak, crest factor and
        kurtosis over the recorded revolutions: the response's periodicity),
        ``replicates``, and the solver's ``steps`` and ``events`` (contact changes of
        the mesh). ``df.attrs``: ``settings`` (the run), ``verdicts``
        (:func:`verdicts`), ``tsa`` (each width's
        :class:`gearcore.analysis.tsa.SynchronousAverage` of replicate 0, with the noise) and
        ``ensemble`` (the replicates' table, one row per width × replicate).

    Raises
    ------
    ValueError
        Widths outside [0, face width) or an empty list; non-positive revolutions,
        replicates or dt; negative noise.
    gearcore.IntegrationError
        A simulation failed.

    Notes
    -----
    Default run: 6 widths × 15 pinion revolutions (2 settling, 12 recorded, 1 of
    margin: 0.6 s simulated at 1500 rpm), output at 20 kHz computed at 80 kHz, twice
    (rectangular and smooth stiffness): 24 s of CPU, 40 s wall measured on the 2 cores
    shared with other jobs (load average ~9); the rectangular wave's stiffness jumps are
    located events, ~2000 per simulated second, the smooth runs cost a third as much.
    ``quick=True``: 5 revolutions per width. The noise ensemble repeats only the
    noise, the TSA and its indicators (the simulation runs once per width).
    """

    overrides = dict(model or {})
    if "defects" in overrides:
        raise ValueError("model: 'defects' is the study's own parameter (give widths=)")
    gear_pair_6dof(**overrides)  # unknown or bad parameters fail here, before any run
    p = {**GEAR_PAIR_6DOF, **overrides}
    face = float(p["face_width"])
    ws = _widths(widths, face)
    for what, value in (
        ("revolutions", revolutions),
        ("settle", settle),
        ("replicates", replicates),
    ):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise ValueError(f"{what} must be an integer >= 1, got {value!r}")
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive output step in s, got {dt!r}")
    if not (isinstance(noise, (int, float)) and math.isfinite(noise) and noise >= 0):
        raise ValueError(f"noise must be a non-negative fraction of the healthy RMS, got {noise!r}")
    if quick:
        revolutions, settle = 3, 1
    if out is not None:
        Path(out).mkdir(parents=True, exist_ok=True)  # fail before the runs, not after
    # The largest defect must leave the pair its 5 % (the model's own check), before
    # any run starts.
    gear_pair_6dof(**overrides, defects=defect(max(ws)))

    z_p = int(p["teeth"][0])
    f_p = float(p["speed"]) / (2 * math.pi)  # pinion rev/s
    # Raw indicators over whole (nominal) revolutions; the TSA gets half a revolution of
    # margin on each side, as it starts at the first whole revolution of the angle. The
    # run goes on another half revolution (ending on the output grid): the decimation
    # filter of the anti-aliased output distorts the last samples (the angle there is
    # not even monotonic).
    window = (settle / f_p, (settle + revolutions) / f_p)
    tsa_window = ((settle - 0.5) / f_p, (settle + revolutions + 0.5) / f_p)
    t_end = math.ceil((settle + revolutions + 1) / f_p / dt) * dt

    done, total = 0, len(ws) * (2 if smooth else 1)

    def run(job):
        nonlocal done
        width, extra = job
        # exact_rms off: the indicators are those of the (anti-aliased) samples, and
        # the quadrature would cost a fifth of the run.
        sol = simulate(
            gear_pair_6dof(**{**overrides, **extra}, defects=defect(width)),
            t_end=t_end,
            dt=dt,
            oversample=OVERSAMPLE,
            exact_rms=False,
        )
        done += 1
        if progress:
            print(f"defect study: {done}/{total} simulations", file=sys.stderr, flush=True)
        return sol

    # Threads, not gearcore.sweep: the sweep has no anti-aliased output (oversample),
    # and the TSA indicators need every signal anyway. simulate releases the GIL.
    variants: list[dict[str, Any]] = [{}] + (
        [{"stiffness": smooth_stiffness(overrides)}] if smooth else []
    )
    with ThreadPoolExecutor(max_workers=threads or os.cpu_count() or 1) as pool:
        runs = list(pool.map(run, [(w, extra) for extra in variants for w in ws]))
    settings = {
        "revolutions": revolutions,
        "settle": settle,
        "dt": dt,
        "t_end": t_end,
        "window": window,
        "tsa_window": tsa_window,
        "noise": noise,
        "seed": seed,
        "replicates": int(replicates),
        "face_width": face,
        "teeth": z_p,
        "pinion_hz": f_p,
        "mesh_hz": z_p * f_p,
        "sensor": SENSOR,
        "load_torque": float(p["load_torque"]),
        "model": sorted(overrides),
        "mesh": "the given stiffness"
        if "stiffness" in overrides
        else "the ISO 6336-1 rectangular wave",
    }
    df = _indicators(ws, runs[: len(ws)], settings)
    if smooth:
        df.attrs["smooth"] = _indicators(
            ws,
            runs[len(ws) :],
            {**settings, "mesh": "a smooth mesh stiffness (same mean, ±10 % cosine)"},
        )
    if out is not None:
        _write(Path(out), df, runs[: len(ws)])
    return df


def _revolution_spread(x: np.ndarray, t: np.ndarray, f_p: float, settle: int, n: int) -> float:
    """The largest relative range (max − min over |mean|) of RMS, peak, crest factor and
    kurtosis over the ``n`` recorded revolutions: 0 for a response periodic in one
    revolution, up to the solver's tolerance and the output grid."""
    per = []
    for j in range(n):
        a, b = (settle + j) / f_p, (settle + j + 1) / f_p
        m = gs.moments(x[(t >= a) & (t < b)])
        per.append([m.rms, m.peak, m.crest_factor, m.kurtosis])
    v = np.asarray(per, dtype=float)
    return float(np.max((v.max(axis=0) - v.min(axis=0)) / np.abs(v.mean(axis=0))))


def _indicators(ws: list[float], solutions: list[Any], settings: dict[str, Any]):
    """The table of one set of runs (one per width), with its verdicts."""
    import pandas as pd

    window, tsa_window = settings["window"], settings["tsa_window"]
    f_p, dt, z_p = settings["pinion_hz"], settings["dt"], settings["teeth"]
    face, revolutions, noise = settings["face_width"], settings["revolutions"], settings["noise"]
    seed, n_rep = settings["seed"], settings.get("replicates", 1)
    healthy = solutions[0]
    sigma = noise * float(gs.rms(healthy.acceleration(SENSOR)[healthy.window(window)]))
    # The TSA's angle grid on the samples (at the nominal speed): whole samples per
    # revolution when dt divides the revolution, else the default power of two.
    per_rev = 1.0 / (f_p * dt)
    spr = int(round(per_rev)) if abs(per_rev - round(per_rev)) < 1e-6 else None
    rows, ensemble, averages = [], [], []
    history: list[list[float]] = [[] for _ in range(n_rep)]  # residual variances per replicate
    for k, (width, sol) in enumerate(zip(ws, solutions)):
        full = sol.acceleration(SENSOR)
        m = gs.moments(full[sol.window(window)])
        s = sol.window(tsa_window)
        t, x, angle = sol.t[s], full[s], sol.position("pinion")[s]
        reps = []
        for r in range(n_rep):
            # One stream per (width, replicate): independent of the number of replicates
            # and of the order they run in.
            rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(k, r)))
            measured = x + sigma * rng.standard_normal(x.size)
            avg = tsa.synchronous_average(
                measured, t=t, angle=angle, revolutions=revolutions, samples_per_rev=spr
            )
            parts = tsa.decompose(avg, z_p)
            if r == 0:
                averages.append(avg)
            history[r].append(float(gs.var(parts.residual)))
            reps.append(
                {
                    "fm4": float(indicators.fm4(parts.difference)),
                    # NA4 as in a run to failure: the mean residual variance of this and
                    # every smaller defect of the same replicate (Zakrajsek et al. 1993),
                    # the widths in increasing order.
                    "na4": float(indicators.na4(parts.residual, history[r][:-1])),
                    "residual_rms": float(math.sqrt(history[r][-1])),
                }
            )
        row: dict[str, Any] = {
            "width_m": width,
            "width_pct": 100.0 * width / face,
            "rms": float(m.rms),
            "peak": float(m.peak),
            "crest_factor": float(m.crest_factor),
            "kurtosis": float(m.kurtosis),
        }
        for key in NOISY:
            e = uncertainty.estimate([q[key] for q in reps])
            row.update({key: e.mean, f"{key}_ci_low": e.ci_low, f"{key}_ci_high": e.ci_high})
        row["revolution_spread"] = _revolution_spread(
            full, sol.t, f_p, settings["settle"], revolutions
        )
        row["replicates"] = n_rep
        row["steps"] = int(sol.stats["steps"])
        row["events"] = int(sol.stats["events"])
        rows.append(row)
        for r, q in enumerate(reps):
            ensemble.append(
                {
                    "width_m": width,
                    "width_pct": row["width_pct"],
                    "replicate": r,
                    **{key: row[key] for key in ("rms", "peak", "crest_factor", "kurtosis")},
                    **q,
                }
            )
    df = pd.DataFrame(rows)
    ens = pd.DataFrame(ensemble)
    for key in INDICATORS:
        df[f"{key}_ratio"] = df[key] / df[key].iloc[0]
    for key in ("fm4", "na4"):
        # Fieller's interval of mean(defect)/mean(healthy), unpaired: independent noise
        # streams. Healthy over itself is the reference, exactly 1.
        base = ens[ens["width_m"] == ws[0]][key].to_numpy()
        lo, hi = [1.0], [1.0]
        for width in ws[1:]:
            e = uncertainty.ratio(ens[ens["width_m"] == width][key].to_numpy(), base)
            lo.append(e.ci_low)
            hi.append(e.ci_high)
        at = df.columns.get_loc(f"{key}_ratio") + 1
        df.insert(at, f"{key}_ratio_ci_low", lo)
        df.insert(at + 1, f"{key}_ratio_ci_high", hi)
    df.attrs["settings"] = dict(settings)
    df.attrs["ensemble"] = ens  # before the verdicts: they test the steps against it
    df.attrs["verdicts"] = verdicts(df)
    df.attrs["tsa"] = averages
    return df


def smooth_stiffness(model: dict[str, Any] | None = None) -> gears.PairStiffness:
    """A smooth mesh stiffness for :func:`gear_pair_6dof` with ``model``'s overrides:
    the mean of its default ISO rectangular wave (light-load corrected at its load),
    varying ±10 % as a cosine at the mesh frequency (:func:`gearcore.gears.mesh_table`
    with the pair's contact ratio, so the tooth pairs are the real ones and a defect
    scales its own pair's share). Its sum has no jumps: a healthy pair is not impulsive.

    Parameters
    ----------
    model : dict, optional
        Overrides of :func:`gearcore.presets.gear_pair_6dof`'s parameters (teeth,
        module, pressure angle, face width, load torque: the ones the stiffness reads).

    Returns
    -------
    gearcore.gears.PairStiffness
        One tooth pair's stiffness (N/m) over its contact, in pinion angle (rad).
    """
    p = {**GEAR_PAIR_6DOF, **(model or {})}
    z1, z2 = p["teeth"]
    pair = gears.GearPair(
        gears.Gear(z1, p["module"], p["pressure_angle"], p["face_width"]),
        gears.Gear(z2, p["module"], p["pressure_angle"], p["face_width"]),
    )
    force = float(p["load_torque"]) / pair.base_radii[1]
    mean = pair.rectangular_wave(load_per_width=force / pair.face_width).mean
    period = pair.mesh_period
    phases = np.arange(16) * period / 16
    return gears.mesh_table(
        phases,
        mean * (1 + 0.1 * np.cos(2 * np.pi * phases / period)),
        period,
        contact_ratio=pair.contact_ratio,
    )


# -- the seed's conclusions, checked --------------------------------------------------------
def _trend(values: np.ndarray) -> str:
    """ "rises" (strictly, every step), "rises overall" (last > first, not every step),
    or "does not rise"."""
    steps = np.diff(values)
    if np.all(steps > 0):
        return "rises"
    if values[-1] > values[0]:
        return "rises overall"
    return "does not rise"


def _first_detection(df, key: str) -> float | None:
    """The smallest width (% of face) whose indicator exceeds healthy by DETECTION_RISE."""
    hit = df[df[f"{key}_ratio"] > 1.0 + DETECTION_RISE]
    return None if hit.empty else float(hit["width_pct"].iloc[0])


def _kurtosis_ahead_from(df) -> float | None:
    """The smallest width (%) from which kurtosis rises more (relative to healthy) than
    the crest factor at every larger width; None if it does not at the largest."""
    k = df["kurtosis_ratio"].to_numpy()[1:]
    c = df["crest_factor_ratio"].to_numpy()[1:]
    for i in range(len(k)):
        if np.all(k[i:] > c[i:]):
            return float(df["width_pct"].iloc[1 + i])
    return None


def _ci(mean: float, low: float, high: float) -> str:
    """``mean [low, high]`` to two significant digits of the interval's half-width (at
    most 4 decimals); the mean alone (3 digits) without an interval."""
    if not (math.isfinite(low) and math.isfinite(high)):
        return f"{mean:.3g}"
    h = 0.5 * (high - low)
    if h <= 0:
        return f"{mean:.4g} (no spread)"
    d = max(0, min(4, 1 - math.floor(math.log10(h))))
    return f"{mean:.{d}f} [{low:.{d}f}, {high:.{d}f}]"


def _ci_of(row: Any, name: str) -> str:
    return _ci(row[name], row[f"{name}_ci_low"], row[f"{name}_ci_high"])


def _bounds(df, key: str, i: int) -> tuple[float, float]:
    """The interval of indicator ``key``'s ratio to healthy at row ``i``: its 95 % CI
    for a noisy indicator, the point itself for a noise-free one (deterministic)."""
    r = float(df[f"{key}_ratio"].iloc[i])
    if f"{key}_ratio_ci_low" in df:
        lo, hi = float(df[f"{key}_ratio_ci_low"].iloc[i]), float(df[f"{key}_ratio_ci_high"].iloc[i])
        if math.isfinite(lo) and math.isfinite(hi):
            return lo, hi
    return r, r


def _significant_detection(df, key: str) -> float | None:
    """The smallest width (% of face) whose ratio's interval lies wholly above
    1 + DETECTION_RISE (a noise-free indicator: its value)."""
    for i in range(1, len(df)):
        if _bounds(df, key, i)[0] > 1.0 + DETECTION_RISE:
            return float(df["width_pct"].iloc[i])
    return None


def _steps_significance(df, key: str) -> str:
    """Which steps between neighbouring widths the replicates resolve (Welch's interval
    of the difference of the means excludes 0), from ``df.attrs["ensemble"]``."""
    ens = df.attrs.get("ensemble")
    if ens is None or len(ens) == 0 or ens["replicate"].nunique() < 2:
        return ""
    pct = df["width_pct"].to_numpy()
    up: list[str] = []
    down: list[str] = []
    flat: list[str] = []
    for i in range(len(df) - 1):
        a = ens[ens["width_m"] == df["width_m"].iloc[i + 1]][key].to_numpy()
        b = ens[ens["width_m"] == df["width_m"].iloc[i]][key].to_numpy()
        e = uncertainty.difference(a, b)
        step = f"{pct[i]:g} → {pct[i + 1]:g} %"
        (up if e.ci_low > 0 else down if e.ci_high < 0 else flat).append(step)
    parts = []
    for name, steps in (("rises", up), ("falls", down), ("is within the noise", flat)):
        if steps:
            parts.append(f"{name} {', '.join(steps)}")
    return "; over the noise replicates (Welch 95 % interval of each step) it " + ", ".join(parts)


def verdicts(df) -> list[dict[str, Any]]:
    """The seed's four conclusions against the table, every word of the evidence
    computed from ``df``.

    Parameters
    ----------
    df : pandas.DataFrame
        The table of :func:`run` (one row per width, with the ratio
        columns and ``attrs["settings"]``).

    Returns
    -------
    list of dict
        One ``{"claim": str, "holds": bool, "evidence": str}`` per conclusion.
    """
    pct = df["width_pct"].to_numpy()
    teeth = df.attrs.get("settings", {}).get("teeth", "z")
    out = []

    def steps_text(key: str) -> str:
        v = df[key].to_numpy()
        falls = [f"{pct[i]:g} → {pct[i + 1]:g} %" for i in range(len(v) - 1) if v[i + 1] <= v[i]]
        return "" if not falls else f"; it does not rise from {', '.join(falls)}"

    def series(key: str) -> str:
        return ", ".join(f"{v:.4g}" for v in df[key])

    for key, claim in (
        ("peak", "The amplitude of the acceleration rises with the defect size"),
        ("crest_factor", "The crest factor rises with the defect size"),
        ("kurtosis", "The kurtosis rises with the defect size"),
    ):
        trend = _trend(df[key].to_numpy())
        evidence = (
            f"{INDICATORS[key]} over widths {', '.join(f'{p:g}' for p in pct)} % of the "
            f"face: {series(key)} ({trend}; ×{df[key + '_ratio'].iloc[-1]:.3g} at "
            f"{pct[-1]:g} %{steps_text(key)})"
        )
        if key == "peak":
            rms_x, peak_x = df["rms_ratio"].iloc[-1], df["peak_ratio"].iloc[-1]
            evidence += f". The RMS {_trend(df['rms'].to_numpy())}: ×{rms_x:.3g}" + (
                f" — the defect acts during one of {teeth} mesh periods per "
                "revolution, so it moves the peak more than the energy"
                if peak_x > rms_x
                else ""
            )
        out.append({"claim": claim, "holds": trend == "rises", "evidence": evidence})

    # "Kurtosis is a better indicator than the crest factor": larger relative rise at
    # every defect width, the smallest included (early detection).
    k_rise = df["kurtosis_ratio"].to_numpy()[1:] - 1.0
    c_rise = df["crest_factor_ratio"].to_numpy()[1:] - 1.0
    better = bool(len(k_rise) and np.all(k_rise > c_rise))
    k_first, c_first = _first_detection(df, "kurtosis"), _first_detection(df, "crest_factor")

    def first(v: float | None) -> str:
        return "never" if v is None else f"from {v:g} %"

    evidence = (
        "relative rise over healthy at "
        + ", ".join(
            f"{p:g} %: kurtosis {100 * k:+.1f} %, crest factor {100 * c:+.1f} %"
            for p, k, c in zip(pct[1:], k_rise, c_rise)
        )
        + f"; a rise of {100 * DETECTION_RISE:g} % is reached by kurtosis {first(k_first)}, "
        f"by the crest factor {first(c_first)}"
    )
    ahead = _kurtosis_ahead_from(df)
    evidence += (
        "; kurtosis rises more than the crest factor at no width"
        if ahead is None
        else f"; kurtosis rises more than the crest factor at every width from {ahead:g} % on"
    )
    best = max(INDICATORS, key=lambda k: df[f"{k}_ratio"].iloc[1] if len(df) > 1 else 0)
    if len(df) > 1:
        evidence += (
            f". At the smallest defect ({pct[1]:g} %) the largest relative rise is "
            f"{INDICATORS[best]}'s (×{df[best + '_ratio'].iloc[1]:.3g})"
        )
    if len(df) > 1 and best in NOISY:
        lo = _bounds(df, best, 1)[0]
        rivals = [k for k in INDICATORS if k != best]
        top_rival = max(rivals, key=lambda k: _bounds(df, k, 1)[1])
        hi = _bounds(df, top_rival, 1)[1]
        evidence += f", 95 % CI [{lo:.3g}, {_bounds(df, best, 1)[1]:.3g}] over the noise " + (
            f"replicates: significantly above every other indicator's (the next, "
            f"{INDICATORS[top_rival]}, at most ×{hi:.3g})"
            if lo > hi
            else f"replicates: not significantly above {INDICATORS[top_rival]}'s (up to ×{hi:.3g})"
        )
    if "revolution_spread" in df:
        evidence += (
            ". Kurtosis and crest factor are of the noise-free response, periodic in one "
            "pinion revolution (largest relative range of RMS, peak, crest factor and "
            f"kurtosis over the recorded revolutions {df['revolution_spread'].max():.1g}): "
            "one number per design, exact to the solver's tolerance, so this comparison "
            "is deterministic (no interval)"
        )
    k0 = float(df["kurtosis"].iloc[0])
    evidence += f". The healthy signal's kurtosis is {k0:.3g} (Gaussian 3, a sine 1.5)" + (
        ": the tooth-pair entries and exits (mesh stiffness jumps) make it "
        f"impulsive in every one of the {teeth} mesh periods of a "
        "revolution, so one more impulse per revolution moves its fourth "
        "moment less than its peak"
        if k0 > 3 and not better
        else ""
    )
    out.append(
        {
            "claim": "Kurtosis is a better indicator than the crest factor "
            "(a larger relative rise at every defect size)",
            "holds": better,
            "evidence": evidence,
        }
    )

    # Not a claim of the seed: the TSA indicators, for the fault detector's choice.
    for key in ("fm4", "na4"):
        v = df[key].to_numpy()
        trend = _trend(v)
        top = int(np.argmax(v))
        text = (
            f"{INDICATORS[key]} {trend} ({series(key)}; healthy {v[0]:.3g}, first "
            f"+{100 * DETECTION_RISE:g} % {first(_first_detection(df, key))})"
        )
        if f"{key}_ratio_ci_low" in df and df["replicates"].iloc[0] > 1:
            text += (
                f"; mean [95 % CI] of the ratio to healthy over {int(df['replicates'].iloc[0])} "
                "noise replicates: "
                + ", ".join(f"{p:g} %: {_ratio_ci(df, key, i)}" for i, p in enumerate(pct) if i > 0)
                + f"; significantly above +{100 * DETECTION_RISE:g} % "
                f"{first(_significant_detection(df, key))}" + _steps_significance(df, key)
            )
        if trend != "rises" and top < len(v) - 1:
            loss = df[df["events"] > 0]["width_pct"]
            text += f"; it peaks at {pct[top]:g} % and falls for wider defects" + (
                f". From {loss.iloc[0]:g} % the mesh also loses contact once per "
                "revolution (contact events in the run), the defect's response "
                "then spreads over more of the revolution, and a kurtosis-type "
                "indicator falls as its signal becomes less impulsive"
                if len(loss)
                else ""
            )
        elif trend != "rises":
            text += steps_text(key)
        out.append(
            {
                "claim": f"(not a seed claim) {INDICATORS[key]} of the TSA",
                "holds": trend == "rises",
                "evidence": text,
            }
        )
    return out


# -- outputs ----------------------------------------------------------------------------------
def _markdown_table(df, columns: Sequence[str]) -> list[str]:
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for i in range(len(df)):  # column by column: iterrows would turn ints into floats
        cells = [
            f"{v:.4g}" if isinstance(v, (float, np.floating)) else str(v)
            for v in (df[c].iloc[i] for c in columns)
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _ratio_ci(df, key: str, i: int) -> str:
    return "×" + _ci(
        float(df[f"{key}_ratio"].iloc[i]),
        float(df[f"{key}_ratio_ci_low"].iloc[i]),
        float(df[f"{key}_ratio_ci_high"].iloc[i]),
    )


def _headline_sentence(df) -> str:
    """One table's part of :func:`headline`: the smallest and the largest defect."""
    pct = df["width_pct"].to_numpy()
    parts = []
    for i in sorted({1, len(df) - 1}):
        k, c = float(df["kurtosis_ratio"].iloc[i]), float(df["crest_factor_ratio"].iloc[i])
        noisy = []
        for key in ("fm4", "na4"):
            lo = float(df[f"{key}_ratio_ci_low"].iloc[i])
            verdict = (
                "significant"
                if lo > 1.0 + DETECTION_RISE
                else "not significant"
                if math.isfinite(lo)
                else "no interval"
            )
            noisy.append(f"{INDICATORS[key]} {_ratio_ci(df, key, i)} ({verdict})")
        parts.append(
            f"at {pct[i]:g} % of the face kurtosis ×{k:.3g} against crest factor ×{c:.3g} "
            f"(deterministic: kurtosis {'more' if k > c else 'not more'} sensitive), "
            + " and ".join(noisy)
        )
    return "; ".join(parts)


def headline(df) -> str:
    """The paragraph the README quotes: the ratios to healthy of the noise-free
    kurtosis and crest factor and of the noisy FM4 and NA4 (mean [95 % CI] over the
    noise replicates, significant when the interval lies above the detection rise) at
    the smallest and the largest defect, for each mesh stiffness.

    Parameters
    ----------
    df : pandas.DataFrame
        The table :func:`run` returns (with its ``attrs``).

    Returns
    -------
    str
        One Markdown paragraph, ending in a newline.
    """
    s = df.attrs["settings"]
    tables = [df] + ([df.attrs["smooth"]] if df.attrs.get("smooth") is not None else [])
    spread = max(float(t["revolution_spread"].max()) for t in tables)
    text = (
        f"Tooth defect study, mean [95 % CI] over {s['replicates']} realizations per width "
        f"of the measurement noise (Gaussian, {100 * s['noise']:g} % of the healthy RMS, "
        f"seed {s['seed']}) for the TSA indicators; RMS, peak, crest factor and kurtosis "
        "are of the noise-free response, periodic in one pinion revolution (largest "
        f"relative range over the recorded revolutions {spread:.1g}), one number per "
        "design, so their comparisons are deterministic. Ratios to healthy (Fieller's "
        "interval, unpaired: independent noise streams), "
        f"'significant' when the interval lies above +{100 * DETECTION_RISE:g} %. "
    )
    text += " ".join(
        f"With {t.attrs['settings']['mesh']}: {_headline_sentence(t)}." for t in tables
    )
    return text + "\n"


def report(df) -> str:
    """The study's Markdown report, generated from its DataFrame.

    Parameters
    ----------
    df : pandas.DataFrame
        The table of :func:`run` (with ``attrs["settings"]`` and, if
        run, ``attrs["smooth"]``).

    Returns
    -------
    str
        Markdown: settings, the indicator table, the seed's conclusions with verdicts.
    """
    s = df.attrs["settings"]
    lines = [
        "# Localized tooth defect: indicators against defect size (seeds/000)",
        "",
        "Generated by `gearcore.studies.tooth_defect_severity` from its DataFrame "
        "(`defect_severity.csv`); do not edit by hand. Model: "
        "`gearcore.presets.gear_pair_6dof` (parameters and their source in its docstring) "
        f"at {60 * s['pinion_hz']:g} rpm and {s['load_torque']:g} N m, mesh stiffness "
        f"{s['mesh']}"
        + (f" (overridden: {', '.join(s['model'])})" if s["model"] else "")
        + "; a spall across "
        f"pinion tooth 0 of the given width (face width {1e3 * s['face_width']:g} mm), "
        "the damaged pair's stiffness scaled by 1 − width/face while that tooth is in "
        f"contact. Signal: the acceleration of `{s['sensor']}` (pinion bearing, along the "
        f"line of action), {s['revolutions']} pinion revolutions after {s['settle']} "
        f"settling ones, output step {s['dt']:g} s. Pinion {s['pinion_hz']:g} Hz, mesh "
        f"{s['mesh_hz']:g} Hz ({s['teeth']} teeth). FM4 (difference signal) and NA4 "
        "(residual signal, the variance averaged over this and the smaller defects, as "
        f"in a run to failure) on the TSA of the signal plus Gaussian noise of "
        f"{100 * s['noise']:g} % of the healthy RMS (seed {s['seed']}); output "
        f"anti-aliased ({OVERSAMPLE}× oversampled).",
        "",
        "## Indicators",
        "",
        *_markdown_table(
            df,
            [
                "width_pct",
                "width_m",
                "rms",
                "peak",
                "crest_factor",
                "kurtosis",
                "fm4",
                "na4",
                "residual_rms",
                "revolution_spread",
                "steps",
                "events",
            ],
        ),
        "",
        "Relative to healthy:",
        "",
        *_markdown_table(df, ["width_pct"] + [f"{k}_ratio" for k in INDICATORS]),
        "",
        *_ensemble_section(df),
        "## The seed's conclusions",
        "",
        "The seed (Abd-elhalim et al., *Dynamic modeling of vehicle gearbox for early "
        "detection of localized tooth defect*): as the defect size increases the amplitude "
        "of the acceleration increases; the crest factor and kurtosis increase with the "
        "fault; kurtosis is the better indicator. Here:",
        "",
    ]
    lines += _verdict_lines(df)
    smooth = df.attrs.get("smooth")
    if smooth is not None:

        def at_end(d, key):
            return float(d[f"{key}_ratio"].iloc[-1])

        better = smooth.attrs["verdicts"][3]["holds"]
        ahead = _kurtosis_ahead_from(smooth)
        lines += [
            "",
            f"## The same with {smooth.attrs['settings']['mesh']}",
            "",
            "Why the mesh stiffness model matters: with "
            f"{df.attrs['settings']['mesh']} the healthy signal has kurtosis "
            f"{df['kurtosis'].iloc[0]:.3g} and crest factor {df['crest_factor'].iloc[0]:.3g}; "
            f"with the smooth stiffness {smooth['kurtosis'].iloc[0]:.3g} and "
            f"{smooth['crest_factor'].iloc[0]:.3g} (`smooth_stiffness`, "
            "`defect_severity_smooth.csv`). At the largest defect kurtosis rises "
            f"×{at_end(df, 'kurtosis'):.3g} vs crest factor ×{at_end(df, 'crest_factor'):.3g} "
            f"there, ×{at_end(smooth, 'kurtosis'):.3g} vs ×{at_end(smooth, 'crest_factor'):.3g} "
            "here. With the smooth stiffness the seed's 'kurtosis is the better "
            "indicator' "
            + (
                "holds at every width"
                if better
                else (
                    "does not hold at every width, but kurtosis rises more than the crest "
                    f"factor at every width from {ahead:g} % on"
                    if ahead is not None
                    else "does not hold at any width"
                )
            )
            + ".",
            "",
            *_markdown_table(
                smooth, ["width_pct"] + list(INDICATORS) + [f"{k}_ratio" for k in INDICATORS]
            ),
            "",
            *_verdict_lines(smooth),
        ]
    lines.append("")
    return "\n".join(lines)


def _ensemble_section(df) -> list[str]:
    """The noise ensemble: what is random, and FM4, NA4, residual RMS with intervals."""
    s = df.attrs["settings"]
    lines = [
        "## The noise ensemble",
        "",
        "The simulated response is periodic (one pinion revolution; `revolution_spread`, "
        "the largest relative range of RMS, peak, crest factor and kurtosis over the "
        f"recorded revolutions, is at most {df['revolution_spread'].max():.1g}): those four "
        "are one number per design, exact to the solver's tolerance, and comparisons "
        "between them are deterministic. The randomness is the measurement noise: "
        f"{s['replicates']} independent realizations per width "
        f"(`SeedSequence({s['seed']}, spawn_key=(width index, replicate))`), the TSA "
        "and its indicators recomputed for each (`defect_ensemble.csv`). Mean [95 % CI] "
        "(Student t); ratios to healthy with Fieller's interval, unpaired (independent "
        "noise streams for the healthy and the damaged gear).",
        "",
        "| width_pct | FM4 | NA4 | residual RMS [m/s²] | FM4 / healthy | NA4 / healthy |",
        "|---|---|---|---|---|---|",
    ]
    for i in range(len(df)):
        row = df.iloc[i]
        ratios = ["1 (reference)"] * 2 if i == 0 else [_ratio_ci(df, k, i) for k in ("fm4", "na4")]
        cells = [f"{row['width_pct']:g}"] + [_ci_of(row, k) for k in NOISY] + ratios
        lines.append("| " + " | ".join(cells) + " |")
    return lines + [""]


def _verdict_lines(df) -> list[str]:
    lines = []
    for v in df.attrs["verdicts"]:
        verdict = (
            ("Rises" if v["holds"] else "Does not rise monotonically")
            if v["claim"].startswith("(not")
            else ("Holds" if v["holds"] else "Does not hold")
        )
        lines.append(f"* **{verdict}** — {v['claim']}: {v['evidence']}.")
    return lines


def _write(out: Path, df, solutions) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = df.attrs["settings"]
    out.mkdir(parents=True, exist_ok=True)
    df.to_csv(out / "defect_severity.csv", index=False)
    if df.attrs.get("smooth") is not None:
        df.attrs["smooth"].to_csv(out / "defect_severity_smooth.csv", index=False)
    (out / "defect_severity.md").write_text(report(df), encoding="utf-8")
    tables = [("rectangular", df)] + (
        [("smooth", df.attrs["smooth"])] if df.attrs.get("smooth") is not None else []
    )
    import pandas as pd

    pd.concat(
        [t.attrs["ensemble"].assign(stiffness=name) for name, t in tables], ignore_index=True
    )[["stiffness", "width_m", "width_pct", "replicate", *INDICATORS, "residual_rms"]].to_csv(
        out / "defect_ensemble.csv", index=False
    )
    (out / "defect_headline.md").write_text(headline(df), encoding="utf-8")
    f_p, f_m, window = s["pinion_hz"], s["mesh_hz"], s["window"]

    # Acceleration per defect size over the first revolutions of the record; dotted
    # lines where the damaged tooth enters contact (whole pinion revolutions: φ = 0 is
    # the start of contact of pinion tooth 0).
    n = len(df)
    fig, axes = plt.subplots(
        n, 1, figsize=(10, 1.6 * n + 1), sharex=True, sharey=True, layout="constrained"
    )
    axes = np.atleast_1d(axes)
    shown = (window[0], min(window[1], window[0] + 4.0 / f_p))
    for ax, sol, (_, row) in zip(axes, solutions, df.iterrows()):
        sl = sol.window(shown)
        ax.plot(sol.t[sl], sol.acceleration(s["sensor"])[sl], lw=0.6)
        for tr in _revolution_times(sol.t[sl], sol.position("pinion")[sl]):
            ax.axvline(tr, color="red", lw=0.6, ls=":")
        ax.set_ylabel("acc. [m/s²]")
        ax.set_title(
            f"defect {row['width_pct']:g} % of the face ({1e3 * row['width_m']:.2g} mm)",
            fontsize=9,
            loc="left",
        )
        ax.grid(True, lw=0.4, alpha=0.6)
    axes[-1].set_xlabel(
        "time [s] (dotted: the damaged tooth enters the mesh, once per pinion revolution)"
    )
    fig.suptitle(f"Pinion bearing acceleration ({s['sensor']}) against defect width")
    fig.savefig(out / "defect_time.png", dpi=110)
    plt.close(fig)

    # Spectra: healthy and the most severe; mesh harmonics and shaft-rate sidebands.
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 7), layout="constrained")
    for idx, style in ((0, dict(color="tab:blue")), (n - 1, dict(color="tab:red", alpha=0.8))):
        sol, row = solutions[idx], df.iloc[idx]
        sl = sol.window(window)
        x = sol.acceleration(s["sensor"])[sl]
        f, amp = spectrum.amplitude_spectrum(x - x.mean(), 1.0 / s["dt"])
        label = f"defect {row['width_pct']:g} %"
        ax1.semilogy(f, amp, lw=0.6, label=label, **style)
        ax2.semilogy(f, amp, lw=0.8, label=label, **style)
    for k in range(1, 5):
        ax1.axvline(k * f_m, color="k", lw=0.8, ls="--")
    for j in range(1, 6):
        for sign in (-1, 1):
            ax2.axvline(f_m + sign * j * f_p, color="grey", lw=0.6, ls=":")
    ax2.axvline(f_m, color="k", lw=0.8, ls="--")
    ax1.set(
        xlim=(0, 4.5 * f_m),
        xlabel="frequency [Hz] (dashed: mesh frequency and harmonics)",
        ylabel="amplitude [m/s²]",
        title="Spectrum of the pinion bearing acceleration",
    )
    ax2.set(
        xlim=(f_m - 6 * f_p, f_m + 6 * f_p),
        xlabel=f"frequency [Hz] (dotted: sidebands f_mesh ± k·{f_p:g} Hz, the pinion rate)",
        ylabel="amplitude [m/s²]",
        title="Around the mesh frequency",
    )
    for ax in (ax1, ax2):
        ax.grid(True, which="both", lw=0.3, alpha=0.5)
        ax.legend(fontsize=8)
    fig.savefig(out / "defect_spectra.png", dpi=110)
    plt.close(fig)

    # Indicators against defect width, normalized to healthy.
    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    for key, label in INDICATORS.items():
        (line,) = ax.plot(df["width_pct"], df[f"{key}_ratio"], "o-", ms=4, label=label)
        if f"{key}_ratio_ci_low" in df:  # the noise ensemble's 95 % interval
            r = df[f"{key}_ratio"].to_numpy()
            lo = np.nan_to_num(r - df[f"{key}_ratio_ci_low"].to_numpy(), posinf=0.0)
            hi = np.nan_to_num(df[f"{key}_ratio_ci_high"].to_numpy() - r, posinf=0.0)
            ax.errorbar(
                df["width_pct"], r, yerr=[lo, hi], fmt="none", color=line.get_color(), capsize=3
            )
    ax.axhline(
        1.0 + DETECTION_RISE,
        color="grey",
        lw=0.8,
        ls=":",
        label=f"+{100 * DETECTION_RISE:g} % (detection)",
    )
    ax.set(
        xlabel="defect width [% of face width]",
        ylabel="indicator / healthy [–]",
        title="Condition indicators against defect size (FM4, NA4: 95 % CI over the noise)",
    )
    ax.set_yscale("log")
    ax.grid(True, which="both", lw=0.4, alpha=0.6)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.savefig(out / "defect_indicators.png", dpi=110)
    plt.close(fig)
