"""Command line (``gearcore ...`` or ``python -m gearcore ...``):

* ``gearcore demo --out DIR``: the main job — the idle-rattle benchmark cases, the
  clutch pre-damper study (seeds/001) and the tooth defect study (seeds/000) with
  figures, tables, sounds and reports;
* ``gearcore study clutch|rattle|defect|all --out DIR``: the reference studies: the
  clutch pre-damper study (``rattle`` is its other name), the tooth defect study
  (seeds/000); ``all`` writes each into its subfolder ``clutch/``, ``defect/``;
* ``gearcore run MODEL.toml --out DIR``: simulate a model file; signals (CSV), figures
  and a summary (Markdown);
* ``gearcore modal MODEL.toml``: its natural frequencies and damping;
* ``gearcore sweep MODEL.toml --set clutch.stiffness=0.1:15:20 --rms loose --out DIR``:
  a grid of variants (``start:stop:count`` linear, ``start:stop:count:log``, or
  ``v1,v2,...``), a table (CSV, Markdown) and a curve per metric.

Exit codes: 0 done, 2 bad input (a one-line message per problem, no traceback), 1 the
solver failed (the partial results are written).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


class _InputError(Exception):
    """A user error: reported in one line, exit code 2."""


def _out_dir(path: str) -> Path:
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _InputError(f"cannot create output folder {path!r}: {exc.strerror}") from None
    return out


def _demo(args) -> int:
    from gearcore.demo import run_main_job

    _out_dir(args.out)
    result = run_main_job(args.out)
    rows = result["benchmark"]
    ri = ", ".join(f"{case} RI {r['rattle_index']:.3g}" for case, r in rows.items())
    print(f"wrote {args.out}/rattle.png, rattle.md, rattle_R1.csv, rattle_R2.csv ({ri})")
    print(f"wrote {args.out}/clutch/clutch_sweep.md and its tables, figures and sounds")
    held = sum(v["holds"] for v in result["defect"].attrs["verdicts"][:4])
    print(f"wrote {args.out}/defect/defect_severity.md and its table and figures "
          f"({held} of the seed's 4 conclusions hold)")
    return 0


def _study(args) -> int:
    from gearcore.studies import clutch_stiffness_sweep

    _out_dir(args.out)
    if args.name in ("defect", "all"):
        # "all": each study in its own subfolder, as in the main job.
        return _defect_study(args) if args.name == "defect" else _all_studies(args)
    df = clutch_stiffness_sweep(args.out)
    print(f"wrote {args.out}/clutch_sweep.md and its tables, figures and sounds "
          f"({len(df)} runs)")
    return 0


def _defect_study(args, out: str | None = None) -> int:
    from gearcore.studies import tooth_defect_severity

    out = out or args.out
    _out_dir(out)
    df = tooth_defect_severity(out)
    held = sum(v["holds"] for v in df.attrs["verdicts"][:4])
    print(f"wrote {out}/defect_severity.md, defect_severity.csv and its figures "
          f"({len(df)} widths; {held} of the seed's 4 conclusions hold)")
    return 0


def _all_studies(args) -> int:
    from gearcore.studies import clutch_stiffness_sweep

    out = Path(args.out)
    df = clutch_stiffness_sweep(out / "clutch")
    print(f"wrote {out}/clutch/clutch_sweep.md and its tables, figures and sounds "
          f"({len(df)} runs)")
    return _defect_study(args, str(out / "defect"))


def _load(path: str):
    from gearcore.modelfile import load_model

    return load_model(path, with_settings=True)


def _run(args) -> int:
    from gearcore.errors import IntegrationError
    from gearcore.simulate import simulate

    model, settings = _load(args.model)
    if args.t_end is not None:
        settings["t_end"] = args.t_end
    if args.dt is not None:
        settings["dt"] = args.dt
    for key in ("t_end", "dt"):
        if key not in settings:
            raise _InputError(f"{args.model}: no {key}: give [simulation] {key} = ... in the "
                              f"file or --{key.replace('_', '-')}")
    out = _out_dir(args.out)
    status = 0
    try:
        sol = simulate(model, **settings)
    except IntegrationError as err:
        print(f"gearcore: solver failed: {err}", file=sys.stderr)
        sol, status = err.solution, 1
    _write_run(out, sol, Path(args.model).stem, settings)
    print(f"wrote {out}/signals.csv, summary.md, velocity.png, force.png"
          + ("" if status == 0 else " (partial: the solver failed)"))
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
    lines = [f"# gearcore run: {stem}", "",
             f"Simulated {sol.t[0]:g}–{sol.t_reached:g} s "
             f"({'complete' if sol.success else 'FAILED'}); settings: "
             + ", ".join(f"{k} = {v}" for k, v in settings.items()) + ".", "",
             "| DOF | RMS acceleration (exact) | peak |abs velocity| |", "|---|---|---|"]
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
        raise _InputError(f"--set {what}: expected start:stop:count[:log] or v1,v2,..., "
                          f"got {spec!r}") from None


def _sweep(args) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gearcore import plotting
    from gearcore.sweep import sweep

    model, settings = _load(args.model)
    for key in ("t_end", "dt"):
        if getattr(args, key) is not None:
            settings[key] = getattr(args, key)
        if key not in settings:
            raise _InputError(f"{args.model}: no {key}: give [simulation] {key} = ... in the "
                              f"file or --{key.replace('_', '-')}")
    if not args.set:
        raise _InputError("sweep: give at least one --set name=values")
    parameters = {}
    for item in args.set:
        name, _, spec = item.partition("=")
        if not spec:
            raise _InputError(f"--set expects name=values, got {item!r}")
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
    (out / "sweep.md").write_text(table.to_markdown() if _has_tabulate() else
                                  table.to_string(), encoding="utf-8")
    first = next(iter(parameters))
    for column in [c for c in table.columns if c.endswith((".rms", ".impacts_per_s"))]:
        fig = plotting.plot_sweep(table, first, column, logx=_is_log(parameters[first]))
        fig.savefig(out / f"{column}.png", dpi=100)
        plt.close(fig)
    failed = int((table["status"] != "ok").sum())
    print(f"wrote {out}/sweep.csv, sweep.md and a figure per metric ({len(table)} variants"
          + (f", {failed} failed)" if failed else ")"))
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
    from gearcore.modal import modal

    model, _ = _load(args.model)
    table = modal(model, clearances="open" if args.open else "contact").table()
    print(table.to_string(index=False, float_format=lambda v: f"{v:.6g}"))
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="gearcore", description="Gear-train vibration simulation (SI units).")
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="the main job: benchmark cases, clutch and defect studies")
    demo.add_argument("--out", default="out/demo", help="output folder (default: out/demo)")
    study = sub.add_parser("study", help="run a reference study; write PNG, CSV, Markdown, WAV")
    study.add_argument("name", choices=["clutch", "rattle", "defect", "all"],
                       help="clutch (or rattle): pre-damper vs neutral rattle; defect: tooth "
                            "defect size vs condition indicators; all: every study, each "
                            "in its subfolder")
    study.add_argument("--out", default="out/study", help="output folder (default: out/study)")
    run = sub.add_parser("run", help="simulate a TOML model file; write CSV, PNG, Markdown")
    run.add_argument("model", help="the model file (see gearcore.modelfile)")
    run.add_argument("--out", default="out/run", help="output folder (default: out/run)")
    run.add_argument("--t-end", type=float, help="end time, s (overrides the file)")
    run.add_argument("--dt", type=float, help="output step, s (overrides the file)")
    modal_cmd = sub.add_parser("modal", help="natural frequencies and damping of a model file")
    modal_cmd.add_argument("model", help="the model file")
    modal_cmd.add_argument("--open", action="store_true", help="clearances open (default: closed)")
    sweep_cmd = sub.add_parser("sweep", help="a grid of variants of a model file; CSV, Markdown, PNG")
    sweep_cmd.add_argument("model", help="the model file")
    sweep_cmd.add_argument("--set", action="append", default=[], metavar="NAME=VALUES",
                           help="a parameter and its values: start:stop:count[:log] or v1,v2,...")
    sweep_cmd.add_argument("--rms", action="append", default=[], metavar="DOF",
                           help="exact RMS acceleration of a DOF (repeatable)")
    sweep_cmd.add_argument("--impacts", action="append", default=[], metavar="ELEMENT",
                           help="impacts per second of a clearance (repeatable)")
    sweep_cmd.add_argument("--window", help="t_from,t_to in s for the metrics")
    sweep_cmd.add_argument("--t-end", type=float, help="end time, s (overrides the file)")
    sweep_cmd.add_argument("--dt", type=float, help="output step, s (overrides the file)")
    sweep_cmd.add_argument("--out", default="out/sweep", help="output folder (default: out/sweep)")
    args = parser.parse_args(argv)

    handlers = {"demo": _demo, "study": _study, "run": _run, "modal": _modal, "sweep": _sweep}
    try:
        return handlers[args.command](args)
    except (_InputError, ValueError, OSError) as exc:
        for line in str(exc).splitlines() or [type(exc).__name__]:
            print(f"gearcore: error: {line}", file=sys.stderr)
        return 2
