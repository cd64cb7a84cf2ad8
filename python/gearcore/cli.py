"""Command line (``gearcore ...`` or ``python -m gearcore ...``):

* ``gearcore demo --out DIR``: the main job — the idle-rattle benchmark cases, the
  clutch pre-damper study, the tooth defect study and the rack-defect study with
  figures, tables, sounds and reports;
* ``gearcore study clutch|rattle|map|calibrate|defect|rack|all --out DIR``: the reference
  studies: the clutch pre-damper study with its rattle map and calibration (``rattle`` is
  its other name; ``map`` and ``calibrate`` run those parts alone), the tooth defect study,
  the rack-defect study; ``all`` writes each into its
  subfolder ``clutch/``, ``defect/``, ``rack/``;
* ``gearcore run MODEL.toml --out DIR``: simulate a model file; signals (CSV), figures
  and a summary (Markdown);
* ``gearcore modal MODEL.toml``: its natural frequencies and damping;
* ``gearcore sweep MODEL.toml --set clutch.stiffness=0.1:15:20 --rms loose --out DIR``:
  a grid of variants (``start:stop:count`` linear, ``start:stop:count:log``, or
  ``v1,v2,...``), a table (CSV, Markdown) and a curve per metric;
* ``gearcore analyze FILE --fs HZ --channels a,b --tacho COL --out DIR``: a measured
  recording (CSV, WAV, NPZ): statistics, spectra, order spectra, harmonics, isolation and
  gear indicators as figures (PNG) and tables (CSV, Markdown).

Exit codes: 0 done, 2 bad input (a one-line message per problem, no traceback), 1 the
solver failed (the partial results are written).

Outputs go under ``--out`` only. Files there of the same names as this run's outputs are
overwritten, and the command says so (``gearcore: note: overwrote N earlier output(s)``
on stderr, with their names); other files are left alone. File names made from names in
the model or the data (a sweep's figure per metric, ``analyze``'s ``tsa_<channel>.png``)
keep letters, digits and ``. _ + -`` and replace every other character (``/``, ``..``
at the start, ...) by ``_``, so they never leave the folder; a name changed that way is
reported. A ``--set`` of a name given twice is an error.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from pathlib import Path


class _InputError(Exception):
    """A user error: reported in one line, exit code 2."""


# Characters kept in file names made from model or data names; the rest become "_".
_UNSAFE = re.compile(r"[^A-Za-z0-9._+-]")
_MAX_STEM = 100  # characters of such a stem (file systems allow 255 bytes a name)
_OVERWRITES = "; earlier outputs of the same names are overwritten, and listed"


def _file_name(out: Path, stem: str, suffix: str, used: set[str]) -> Path:
    """``out / (safe stem + suffix)``: ``stem`` (a DOF, element or channel name) with
    unsafe characters replaced and leading dots made ``_`` (no ``..``, no hidden files),
    made unique among ``used`` (case-insensitively) and checked to stay inside ``out``
    (an existing symlink there pointing elsewhere is refused)."""
    safe = _UNSAFE.sub("_", stem)[:_MAX_STEM]
    safe = re.sub(r"^\.+", lambda m: "_" * len(m.group()), safe) or "_"
    name, k = safe + suffix, 2
    while name.lower() in used:
        name, k = f"{safe}-{k}{suffix}", k + 1
    used.add(name.lower())
    path = out / name
    if path.resolve().parent != out.resolve():
        raise _InputError(
            f"{path}: resolves outside the output folder {str(out)!r} (a "
            "symbolic link?); remove it or choose another --out"
        )
    return path


def _snapshot(out: Path) -> dict[str, tuple[int, int]]:
    """(mtime ns, size) of the files in ``out`` and two levels of subfolders (the demo
    writes into ``clutch/``, ``defect/``, ``rack/``), at most 10 000 of them: the
    overwritten ones are those that changed."""
    files: dict[str, tuple[int, int]] = {}
    if not out.is_dir():
        return files
    base = len(out.parts)
    for folder, subfolders, names in os.walk(out):
        if len(Path(folder).parts) - base >= 2:
            subfolders[:] = []
        for name in names:
            path = os.path.join(folder, name)
            try:
                st = os.lstat(path)
            except OSError:
                continue
            files[os.path.relpath(path, out)] = (st.st_mtime_ns, st.st_size)
            if len(files) >= 10_000:
                return files
    return files


def _report_overwritten(out: Path, before: dict[str, tuple[int, int]]) -> None:
    changed = []
    for rel, old in before.items():
        try:
            st = os.lstat(out / rel)
        except OSError:
            continue
        if (st.st_mtime_ns, st.st_size) != old:
            changed.append(rel)
    if changed:
        shown = ", ".join(sorted(changed)[:8]) + (", ..." if len(changed) > 8 else "")
        print(
            f"gearcore: note: overwrote {len(changed)} earlier output(s) in {out}: {shown}",
            file=sys.stderr,
        )


def _out_dir(path: str) -> Path:
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _InputError(f"cannot create output folder {path!r}: {exc.strerror}") from None
    return out


def _demo(args) -> int:
    from gearcore.studies.demo import run_main_job

    _out_dir(args.out)
    result = run_main_job(args.out)
    rows = result["benchmark"]
    ri = ", ".join(f"{case} RI {r['rattle_index']:.3g}" for case, r in rows.items())
    print(f"wrote {args.out}/rattle.png, rattle.md, rattle_R1.csv, rattle_R2.csv ({ri})")
    print(f"wrote {args.out}/clutch/clutch_sweep.md and its tables, figures and sounds")
    print(
        f"wrote {args.out}/clutch/clutch_map.md, its table and figure ({_map_runs(result['map'])})"
    )
    print(
        f"wrote {args.out}/clutch/clutch_calibration.md, its tables and figure "
        f"({_calibration_runs(result['calibration'])})"
    )
    held = sum(v["holds"] for v in result["defect"].attrs["verdicts"][:4])
    print(
        f"wrote {args.out}/defect/defect_severity.md and its table and figures "
        f"({held} of the seed's 4 conclusions hold)"
    )
    print(
        f"wrote {args.out}/rack/rack_defects.md and its tables and figures "
        f"({len(result['rack'])} nominal runs and their ensemble)"
    )
    return 0


def _study(args) -> int:
    _out_dir(args.out)
    if args.name == "defect":
        return _defect_study(args)
    if args.name == "rack":
        return _rack_study(args)
    if args.name == "map":
        return _map_study(args.out)
    if args.name == "calibrate":
        return _calibration_study(args.out)
    if args.name == "all":  # each study in its own subfolder, as in the main job
        return _all_studies(args)
    return _clutch_study(args.out)


def _clutch_study(out: str | Path) -> int:
    """The clutch study, its rattle map and its calibration, all into ``out``."""
    from gearcore.studies.clutch_stiffness import clutch_stiffness_sweep

    df = clutch_stiffness_sweep(out)
    print(f"wrote {out}/clutch_sweep.md and its tables, figures and sounds ({_clutch_runs(df)})")
    return _map_study(out) or _calibration_study(out)


def _map_study(out: str | Path) -> int:
    from gearcore.studies import rattle_map

    df = rattle_map.run(out)
    print(
        f"wrote {out}/clutch_map.md, clutch_map.csv, clutch_map_limits.csv, "
        f"clutch_map_headline.md and clutch_map.png ({_map_runs(df)})"
    )
    return 0


def _calibration_study(out: str | Path) -> int:
    from gearcore.studies import clutch_calibration

    fits = clutch_calibration.run(out)
    print(
        f"wrote {out}/clutch_calibration.md, clutch_calibration.csv, "
        f"clutch_calibration_unknowns.csv and clutch_calibration.png ({_calibration_runs(fits)})"
    )
    return 0


def _calibration_runs(fits) -> str:
    """What the calibration evaluated: points per order."""
    return ", ".join(f"order {o}: {len(f.calibration.evaluations)} points" for o, f in fits.items())


def _map_runs(df) -> str:
    """What the rattle map ran: its cells times the replicates."""
    return f"{len(df)} cells x {df.attrs['replicates']} replicates"


def _clutch_runs(df) -> str:
    """What the clutch study ran: Table I's designs times the replicates."""
    return f"{len(df)} Table I designs x {df.attrs['ensemble']['replicates']} replicates"


def _defect_study(args, out: str | None = None) -> int:
    from gearcore.studies import tooth_defect_severity

    out = out or args.out
    _out_dir(out)
    df = tooth_defect_severity.run(out)
    held = sum(v["holds"] for v in df.attrs["verdicts"][:4])
    print(
        f"wrote {out}/defect_severity.md, defect_severity.csv, defect_ensemble.csv, "
        f"defect_headline.md and its figures ({len(df)} widths; {held} of the seed's 4 "
        "conclusions hold)"
    )
    return 0


def _rack_study(args, out: str | None = None) -> int:
    from gearcore.studies import rack_defects

    out = out or args.out
    _out_dir(out)
    df = rack_defects.run(out)
    print(
        f"wrote {out}/rack_defects.md, rack_defects.csv, rack_reductions.csv, "
        f"rack_ensemble.csv, rack_design_space.csv and their figures ({len(df)} nominal "
        f"runs: {df.condition.nunique()} rack conditions, rigid and floating; their "
        "ensemble; the floating idler's springs)"
    )
    return 0


def _all_studies(args) -> int:
    out = Path(args.out)
    code = _clutch_study(out / "clutch")
    code = code or _defect_study(args, str(out / "defect"))
    return code or _rack_study(args, str(out / "rack"))


def _load(path: str):
    from gearcore.io.model_file import load_model

    return load_model(path, with_settings=True)


def _run(args) -> int:
    from gearcore.errors import IntegrationError
    from gearcore.simulation.run import simulate

    model, settings = _load(args.model)
    if args.t_end is not None:
        settings["t_end"] = args.t_end
    if args.dt is not None:
        settings["dt"] = args.dt
    for key in ("t_end", "dt"):
        if key not in settings:
            raise _InputError(
                f"{args.model}: no {key}: give [simulation] {key} = ... in the "
                f"file or --{key.replace('_', '-')}"
            )
    out = _out_dir(args.out)
    status = 0
    try:
        sol = simulate(model, **settings)
    except IntegrationError as err:
        print(f"gearcore: solver failed: {err}", file=sys.stderr)
        sol, status = err.solution, 1
    _write_run(out, sol, Path(args.model).stem, settings)
    print(
        f"wrote {out}/signals.csv, summary.md, velocity.png, force.png"
        + ("" if status == 0 else " (partial: the solver failed)")
    )
    return status


def _write_run(out: Path, sol, stem: str, settings: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sol.to_csv(out / "signals.csv")
    fig = sol.plot_time(quantity="velocity")
    fig.savefig(out / "velocity.png", dpi=100)
    plt.close(fig)
    if sol.elements:
        fig = sol.plot_force()
        fig.savefig(out / "force.png", dpi=100)
        plt.close(fig)
    stats = sol.stats
    events = sol.events
    lines = [
        f"# gearcore run: {stem}",
        "",
        f"Simulated {sol.t[0]:g}–{sol.t_reached:g} s "
        f"({'complete' if sol.success else 'FAILED'}); settings: "
        + ", ".join(f"{k} = {v}" for k, v in settings.items())
        + ".",
        "",
        "| DOF | RMS acceleration (exact) | peak |abs velocity| |",
        "|---|---|---|",
    ]
    for dof in sol.dofs:
        rms = sol.rms(dof) if len(sol.t) > 1 else float("nan")
        lines.append(f"| {dof} | {rms:.4g} | {abs(sol.velocity(dof)).max():.4g} |")
    lines += ["", "| element | events |", "|---|---|"]
    for e in sol.elements:
        lines.append(f"| {e} | {int((events.element == e).sum())} |")
    lines += ["", "Solver: " + ", ".join(f"{k} {v}" for k, v in stats.items()), ""]
    (out / "summary.md").write_text("\n".join(lines), encoding="utf-8")


def _values(spec: str, what: str):
    """``a:b:n`` (linear), ``a:b:n:log`` or ``v1,v2,...`` as a list of floats."""
    import numpy as np

    try:
        if ":" in spec:
            parts = spec.split(":")
            if len(parts) not in (3, 4) or (len(parts) == 4 and parts[3] != "log"):
                raise ValueError
            start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
            if count < 1:
                raise ValueError
            if len(parts) == 4:
                if start <= 0 or stop <= 0:
                    raise ValueError
                return list(np.geomspace(start, stop, count))
            return list(np.linspace(start, stop, count))
        return [float(v) for v in spec.split(",")]
    except ValueError:
        raise _InputError(
            f"--set {what}: expected start:stop:count[:log] or v1,v2,..., got {spec!r}"
        ) from None


def _sweep(args) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gearcore import plotting
    from gearcore.simulation.sweeps import sweep

    model, settings = _load(args.model)
    for key in ("t_end", "dt"):
        if getattr(args, key) is not None:
            settings[key] = getattr(args, key)
        if key not in settings:
            raise _InputError(
                f"{args.model}: no {key}: give [simulation] {key} = ... in the "
                f"file or --{key.replace('_', '-')}"
            )
    if not args.set:
        raise _InputError("sweep: give at least one --set name=values")
    parameters = {}
    for item in args.set:
        name, _, spec = item.partition("=")
        if not spec:
            raise _InputError(f"--set expects name=values, got {item!r}")
        if name.strip() in parameters:  # the second would silently replace the first
            raise _InputError(
                f"--set {name.strip()} is given twice (the second: {item!r}); "
                "give each parameter once"
            )
        parameters[name.strip()] = _values(spec.strip(), name)
    window = None
    if args.window:
        try:
            window = tuple(float(v) for v in args.window.split(","))
        except ValueError:
            raise _InputError(f"--window expects t_from,t_to in s, got {args.window!r}") from None
    metrics = [sweep.rms(d, window=window) for d in args.rms]
    metrics += [sweep.impacts(e, window=window) for e in args.impacts]
    if not metrics:
        raise _InputError("sweep: give at least one metric (--rms DOF, --impacts ELEMENT)")
    out = _out_dir(args.out)
    table = sweep(model, parameters, metrics=metrics, progress=True, **settings)
    table.to_csv(out / "sweep.csv")
    (out / "sweep.md").write_text(
        table.to_markdown() if _has_tabulate() else table.to_string(), encoding="utf-8"
    )
    first = next(iter(parameters))
    used = {"sweep.csv", "sweep.md"}
    renamed = []
    for column in [c for c in table.columns if c.endswith((".rms", ".impacts_per_s"))]:
        # The column names a DOF or element of the model file: "../x" or "/etc/x" must
        # not become a path.
        path = _file_name(out, column, ".png", used)
        if path.name != f"{column}.png":
            renamed.append(f"{column!r} -> {path.name}")
        fig = plotting.plot_sweep(table, first, column, logx=_is_log(parameters[first]))
        fig.savefig(path, dpi=100)
        plt.close(fig)
    failed = int((table["status"] != "ok").sum())
    print(
        f"wrote {out}/sweep.csv, sweep.md and a figure per metric ({len(table)} variants"
        + (f", {failed} failed)" if failed else ")")
    )
    if renamed:
        print("figure names made safe: " + "; ".join(renamed))
    return 0


def _has_tabulate() -> bool:
    try:
        import tabulate  # noqa: F401
    except ImportError:
        return False
    return True


def _is_log(values) -> bool:
    return len(values) > 2 and min(values) > 0 and max(values) / min(values) > 50


def _modal(args) -> int:
    from gearcore.dynamics.modal import modal

    model, _ = _load(args.model)
    table = modal(model, clearances="open" if args.open else "contact").table()
    print(table.to_string(index=False, float_format=lambda v: f"{v:.6g}"))
    return 0


def _pairs(items: list[str], option: str) -> dict[str, str]:
    """``["ch=value", ...]`` as a dict."""
    out = {}
    for item in items:
        name, _, value = item.partition("=")
        if not name.strip() or not value.strip():
            raise _InputError(f"{option} expects CHANNEL=VALUE, got {item!r}")
        out[name.strip()] = value.strip()
    return out


def _floats(spec: str | None, option: str) -> list[float] | None:
    if spec is None:
        return None
    try:
        return [float(v) for v in spec.split(",")]
    except ValueError:
        raise _InputError(f"{option} expects numbers separated by commas, got {spec!r}") from None


def _analyze(args) -> int:
    """``gearcore analyze``: read a recording, write its figures and tables under --out."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gearcore.results.recording import read_recording, to_markdown
    from gearcore.units import to_rpm

    suffix = Path(args.file).suffix.lower()
    options: dict = {}
    if args.channels:
        options["channels"] = [c.strip() for c in args.channels.split(",")]
    for key in ("tacho", "angle"):
        if getattr(args, key) is not None:
            options[key] = getattr(args, key)
    if args.ppr is not None:
        options["pulses_per_rev"] = args.ppr
    if args.unit:
        options["units"] = _pairs(args.unit, "--unit")
    if args.sensitivity:
        options["sensitivity"] = _pairs(args.sensitivity, "--sensitivity")
    if suffix in (".csv", ".txt", ".npz"):
        if args.fs is not None:
            options["fs"] = args.fs
        if args.time is not None:
            options["time"] = args.time
    elif suffix == ".wav" and (args.fs is not None or args.time is not None):
        raise _InputError(f"{args.file}: a WAV file carries its sampling rate; drop --fs/--time")
    if args.units_row:
        if suffix not in (".csv", ".txt"):
            raise _InputError("--units-row is for CSV files")
        options["units_row"] = True
    if args.names:
        if suffix != ".wav":
            raise _InputError("--names is for WAV files (CSV and NPZ name their columns)")
        options["names"] = [n.strip() for n in args.names.split(",")]
    window = _floats(args.window, "--window")
    if window is not None and len(window) != 2:
        raise _InputError(f"--window expects t_from,t_to in s, got {args.window!r}")
    orders = _floats(args.orders, "--orders")
    isolation = None
    if args.isolation:
        isolation = [c.strip() for c in args.isolation.split(",")]
        if len(isolation) != 2 or not orders:
            raise _InputError("--isolation expects SOURCE,TARGET and needs --orders")
    rec = read_recording(args.file, **options)
    has_shaft = rec.tacho is not None or rec.angle_channel is not None
    if (orders or args.teeth) and not has_shaft:
        raise _InputError("--orders and --teeth need a shaft reference: --tacho COL or --angle COL")
    out = _out_dir(args.out)
    written: list[str] = []
    used = {"summary.md"}

    def table(frame, stem: str, title: str) -> str:
        frame.to_csv(out / f"{stem}.csv")
        text = f"## {title}\n\n" + to_markdown(frame)
        (out / f"{stem}.md").write_text(text, encoding="utf-8")
        written.extend([f"{stem}.csv", f"{stem}.md"])
        return text

    def figure(fig, stem: str) -> None:
        fig.savefig(out / f"{stem}.png", dpi=100)
        plt.close(fig)
        written.append(f"{stem}.png")

    sections = [
        f"# gearcore analyze: {Path(args.file).name}",
        "",
        f"{len(rec.signals)} channel(s), {len(rec)} samples at {rec.fs:.6g} Hz "
        f"({rec.duration:.6g} s)"
        + (
            f"; mean shaft speed {to_rpm(rec.mean_speed(window=window)):.6g} rpm"
            if has_shaft
            else ""
        )
        + ".",
        "",
    ]
    sections.append(table(rec.statistics(window=window), "statistics", "Statistics"))
    figure(rec.plot_time(), "time")
    figure(rec.plot_spectrum(window=window, orders=orders or ()), "spectrum")
    if has_shaft:
        top = max((orders or []) + ([args.teeth] if args.teeth else []), default=None)
        figure(
            rec.plot_order_spectrum(
                window=window, orders=orders or (), max_order=2.5 * top if top else None
            ),
            "order_spectrum",
        )
    if orders:
        sections.append(
            table(
                rec.harmonics(orders=orders, window=window),
                "harmonics",
                "Harmonic amplitudes at shaft orders (least squares)",
            )
        )
    if isolation:
        import pandas as pd

        values = rec.isolation(*isolation, orders=orders, window=window)
        frame = pd.DataFrame({"order": orders, "isolation_percent": values}).set_index("order")
        sections.append(
            table(frame, "isolation", f"Vibration isolation {isolation[0]} → {isolation[1]} [%]")
        )
    if args.teeth:
        sections.append(
            table(
                rec.indicator_table(teeth=args.teeth, window=window),
                "indicators",
                f"Gear condition indicators ({args.teeth} teeth)",
            )
        )
        for c in rec.signals:
            # Channel names come from the file (a CSV header): made safe as file names.
            name = _file_name(out, f"tsa_{c}", ".png", used).name[: -len(".png")]
            figure(rec.plot_tsa(c, window=window), name)
    (out / "summary.md").write_text("\n".join(sections), encoding="utf-8")
    written.append("summary.md")
    print(f"wrote {out}/" + ", ".join(written))
    return 0


def _add_analyze_parser(sub) -> None:
    p = sub.add_parser(
        "analyze", help="analyse a measured recording (CSV, WAV, NPZ); PNG, CSV, Markdown"
    )
    p.add_argument("file", help="the recording: .csv/.txt, .wav or .npz")
    p.add_argument("--fs", type=float, help="sampling rate, Hz (CSV/NPZ without a time column)")
    p.add_argument("--time", help="time column, s (CSV/NPZ), by name or index")
    p.add_argument("--channels", help="channels to analyse, by name or index: a,b,...")
    p.add_argument("--names", help="channel names of a WAV file: a,b,...")
    p.add_argument("--tacho", help="tacho pulse-train channel")
    p.add_argument("--ppr", type=int, help="tacho pulses per revolution (default 1)")
    p.add_argument("--angle", help="encoder angle channel, rad (or deg with --unit)")
    p.add_argument(
        "--units-row", action="store_true", help="CSV: the row after the header holds the units"
    )
    p.add_argument(
        "--unit",
        action="append",
        default=[],
        metavar="CH=UNIT",
        help="unit of a channel, e.g. acc=g (converted to SI; repeatable)",
    )
    p.add_argument(
        "--sensitivity",
        action="append",
        default=[],
        metavar="CH=SENS",
        help="sensor sensitivity, e.g. 'acc=100 mV/g' (repeatable)",
    )
    p.add_argument("--window", help="t_from,t_to in s")
    p.add_argument("--orders", help="shaft orders for harmonic amplitudes: 1,2,...")
    p.add_argument(
        "--isolation",
        metavar="SOURCE,TARGET",
        help="vibration isolation %% between two channels at --orders",
    )
    p.add_argument(
        "--teeth",
        type=int,
        help="teeth of the gear on the reference shaft: TSA and condition indicators",
    )
    p.add_argument(
        "--out", default="out/analyze", help=f"output folder (default: out/analyze){_OVERWRITES}"
    )


def main(argv: list[str] | None = None) -> int:
    """Run the ``gearcore`` command (see the module docstring).

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program name (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit code: 0 done, 2 bad input (one line per problem on stderr, no
        traceback), 1 the solver failed (the partial results are written).
    """
    parser = argparse.ArgumentParser(
        prog="gearcore",
        description="Gear-train vibration simulation (SI units).",
        epilog="Outputs go under --out only; files there of the same names are overwritten "
        "and listed on stderr; file names made from model or data names keep only "
        "letters, digits and . _ + - . Exit codes: 0 done, 2 bad input, 1 the solver "
        "failed (partial results written).",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser(
        "demo", help="the main job: benchmark cases, clutch, defect and rack studies"
    )
    demo.add_argument(
        "--out", default="out/demo", help=f"output folder (default: out/demo){_OVERWRITES}"
    )
    study = sub.add_parser("study", help="run a reference study; write PNG, CSV, Markdown, WAV")
    study.add_argument(
        "name",
        choices=["clutch", "rattle", "map", "calibrate", "defect", "rack", "all"],
        help="clutch (or rattle): pre-damper vs neutral rattle, with the rattle map and "
        "the calibration; map: the rattle map alone (idle-stage stiffness x excitation); "
        "calibrate: the paper's unknowns fitted to its Table I alone; defect: tooth "
        "defect size vs condition indicators; rack: rack errors vs "
        "vibration severity, rigid vs floating idler; all: every study, "
        "each in its subfolder",
    )
    study.add_argument(
        "--out", default="out/study", help=f"output folder (default: out/study){_OVERWRITES}"
    )
    run = sub.add_parser("run", help="simulate a TOML model file; write CSV, PNG, Markdown")
    run.add_argument("model", help="the model file (see gearcore.io.model_file)")
    run.add_argument(
        "--out", default="out/run", help=f"output folder (default: out/run){_OVERWRITES}"
    )
    run.add_argument("--t-end", type=float, help="end time, s (overrides the file)")
    run.add_argument("--dt", type=float, help="output step, s (overrides the file)")
    modal_cmd = sub.add_parser("modal", help="natural frequencies and damping of a model file")
    modal_cmd.add_argument("model", help="the model file")
    modal_cmd.add_argument("--open", action="store_true", help="clearances open (default: closed)")
    sweep_cmd = sub.add_parser(
        "sweep", help="a grid of variants of a model file; CSV, Markdown, PNG"
    )
    sweep_cmd.add_argument("model", help="the model file")
    sweep_cmd.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUES",
        help="a parameter and its values: start:stop:count[:log] or "
        "v1,v2,... (each parameter once)",
    )
    sweep_cmd.add_argument(
        "--rms",
        action="append",
        default=[],
        metavar="DOF",
        help="exact RMS acceleration of a DOF (repeatable)",
    )
    sweep_cmd.add_argument(
        "--impacts",
        action="append",
        default=[],
        metavar="ELEMENT",
        help="impacts per second of a clearance (repeatable)",
    )
    sweep_cmd.add_argument("--window", help="t_from,t_to in s for the metrics")
    sweep_cmd.add_argument("--t-end", type=float, help="end time, s (overrides the file)")
    sweep_cmd.add_argument("--dt", type=float, help="output step, s (overrides the file)")
    sweep_cmd.add_argument(
        "--out", default="out/sweep", help=f"output folder (default: out/sweep){_OVERWRITES}"
    )
    _add_analyze_parser(sub)
    args = parser.parse_args(argv)

    handlers = {"demo": _demo, "study": _study, "run": _run, "modal": _modal, "sweep": _sweep}
    handlers["analyze"] = _analyze
    out = Path(args.out) if getattr(args, "out", None) else None
    before = _snapshot(out) if out is not None else {}
    try:
        return handlers[args.command](args)
    except (_InputError, ValueError, OSError) as exc:
        for line in str(exc).splitlines() or [type(exc).__name__]:
            print(f"gearcore: error: {line}", file=sys.stderr)
        return 2
    finally:
        if before and out is not None:
            _report_overwritten(out, before)
