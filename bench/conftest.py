"""Machine-readable benchmark results: the ``record`` fixture and the JSON written at the
end of the session.

Each benchmark calls ``record(group, name, value, unit, baseline=..., baseline_value=...,
**info)`` for every figure it reports: gearcore's median (or count: instructions) and the
baseline it is compared with, measured in the same run (scipy, the bare CVODE floor,
numba + numbalsoda, a ``simulate`` loop, 1 thread). ``speedup`` is
``baseline_value / value``: above 1 gearcore is faster (or counts fewer) than the
baseline, below 1 it is slower; a ratio "1.11x the floor" is ``1 / speedup``. ``info``
holds what the figure depends on (rtol, error, steps, variants, ...).

At the end of the session every record goes to ``bench/results/measurements.json``
(``GEARCORE_BENCH_JSON`` overrides the path) with the run's context: date (UTC), git
commit, gearcore version, Python, CPU count, load average at start and end, pytest's exit
status and the ``GEARCORE_BENCH_*`` settings (reduced sizes); each record carries its
test's id and outcome (a record made before a failing assertion is marked "failed").
Nothing is written when no record was made. ``tools/dev.sh bench`` also writes
pytest-benchmark's own JSON (bench_overhead) to ``bench/results/pytest-benchmark.json``.
"""

from __future__ import annotations

import datetime
import json
import math
import os
import platform
import subprocess
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_JSON = ROOT / "bench" / "results" / "measurements.json"
SCHEMA = 1

_RECORDS: list[dict[str, Any]] = []
_OUTCOMES: dict[str, str] = {}  # test id -> passed / failed / skipped
_LOAD: dict[str, list[float] | None] = {}


def _load() -> list[float] | None:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:  # not every platform has one
        return None


def _number(value: Any, what: str) -> float | int:
    """A plain JSON number from a Python or numpy scalar; no NaN or infinity."""
    try:
        v = value.item() if hasattr(value, "item") else value
    except (TypeError, ValueError):
        v = value
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise TypeError(f"record: {what} must be a number, got {value!r}")
    if not math.isfinite(v):
        raise ValueError(f"record: {what} must be finite, got {value!r}")
    return v


_LOAD["start"] = _load()  # pytest_sessionstart refines it when this conftest is loaded early


def add_record(
    group: str,
    name: str,
    value: float,
    unit: str = "s",
    *,
    baseline: str | None = None,
    baseline_value: float | None = None,
    test: str | None = None,
    **info: Any,
) -> dict[str, Any]:
    """Append one measurement (see the module docstring); returns the record."""
    if not group or not name:
        raise ValueError(f"record: group and name must be non-empty, got {group!r}, {name!r}")
    if (baseline is None) != (baseline_value is None):
        raise ValueError(
            f"record {group!r}/{name!r}: give baseline and baseline_value together "
            f"(got baseline={baseline!r}, baseline_value={baseline_value!r})"
        )
    v = _number(value, "value")
    rec: dict[str, Any] = {"group": group, "name": name, "value": v, "unit": unit}
    if baseline is not None:
        b = _number(baseline_value, "baseline_value")
        rec.update(baseline=baseline, baseline_value=b, speedup=b / v if v else None)
    rec.update(test=test, outcome=None, info=info)  # outcome: filled in at the end
    _RECORDS.append(rec)
    return rec


@pytest.fixture
def record(request):
    """``record(group, name, value, unit="s", *, baseline=None, baseline_value=None,
    **info)``: one measured median (or count) and the baseline measured in the same run;
    ``speedup = baseline_value / value`` (> 1: gearcore faster)."""

    def _record(group, name, value, unit="s", *, baseline=None, baseline_value=None, **info):
        return add_record(
            group,
            name,
            value,
            unit,
            baseline=baseline,
            baseline_value=baseline_value,
            test=request.node.nodeid,
            **info,
        )

    return _record


def _json_default(obj: Any) -> Any:
    if hasattr(obj, "tolist"):  # numpy scalars and arrays
        return obj.tolist()
    if isinstance(obj, (set, frozenset, tuple)):
        return list(obj)
    return str(obj)  # paths, enums, ...


def _git_commit() -> str | None:
    try:
        run = subprocess.run(
            ["git", "-C", str(ROOT), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
        )
        dirty = subprocess.run(
            ["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None
    return run.stdout.strip() + ("-dirty" if dirty else "")


def _gearcore_version() -> str | None:
    try:
        import gearcore

        return str(gearcore.__version__)
    except Exception:  # an unbuilt tree still gets its records written
        return None


def pytest_sessionstart(session):
    _LOAD["start"] = _load()


def pytest_runtest_logreport(report):
    # The call's outcome, or a failure in setup or teardown: a record made before a
    # failing assertion stays in the file, marked.
    if report.when == "call" or report.failed:
        if _OUTCOMES.get(report.nodeid) != "failed":
            _OUTCOMES[report.nodeid] = report.outcome


def pytest_sessionfinish(session, exitstatus):
    if not _RECORDS:
        return
    path = Path(os.environ.get("GEARCORE_BENCH_JSON") or DEFAULT_JSON)
    doc = {
        "schema": SCHEMA,
        "speedup": "baseline_value / value (> 1: gearcore faster than the baseline)",
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "commit": _git_commit(),
        "gearcore": _gearcore_version(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "cpu_count": os.cpu_count(),
        "load_average": {"start": _LOAD.get("start"), "end": _load()},
        "exit_status": int(exitstatus),
        "settings": {k: v for k, v in sorted(os.environ.items()) if k.startswith("GEARCORE_BENCH")},
        "records": [dict(r, outcome=_OUTCOMES.get(r["test"], r["outcome"])) for r in _RECORDS],
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=1, default=_json_default) + "\n")
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    if reporter is not None:
        reporter.write_line(f"bench: {len(_RECORDS)} measurements written to {path}")
