"""README numbers are quoted from the main job's outputs (tools/quoted.py): the markers
parse, name files the studies write, and `check` fails on a drifted passage. The
comparison against a real main job runs in .ci/run, after the main job."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _tool():
    spec = importlib.util.spec_from_file_location("quoted", ROOT / "tools" / "quoted.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_readme_quotes_the_rack_headline():
    quoted = _tool()
    found = dict(quoted.passages((ROOT / "README.md").read_text(encoding="utf-8")))
    assert "rack/rack_headline.md" in found
    assert found["rack/rack_headline.md"].startswith("Floating idler's reduction of V_s")


def test_readme_quotes_the_clutch_headline():
    quoted = _tool()
    found = dict(quoted.passages((ROOT / "README.md").read_text(encoding="utf-8")))
    assert "clutch/clutch_headline.md" in found
    # The opening clutch_stiffness.headline writes (tests/studies/test_clutch_study.py).
    assert found["clutch/clutch_headline.md"].startswith("Clutch study, mean [95 % CI]")


def test_readme_quotes_the_defect_headline():
    quoted = _tool()
    found = dict(quoted.passages((ROOT / "README.md").read_text(encoding="utf-8")))
    assert "defect/defect_headline.md" in found
    # The opening tooth_defect_severity.headline writes (tests/studies/test_defect_study.py).
    assert found["defect/defect_headline.md"].startswith("Tooth defect study, mean [95 % CI]")


def test_check_fails_on_a_drifted_passage_and_update_repairs_it(tmp_path, capsys):
    quoted = _tool()
    (tmp_path / "out" / "rack").mkdir(parents=True)
    (tmp_path / "out" / "rack" / "h.md").write_text("V_s falls by 19.8 %.\n")
    readme = tmp_path / "README.md"
    readme.write_text(
        "Intro.\n<!-- quoted: rack/h.md -->\nV_s falls by 20.0 %.\n<!-- /quoted -->\n"
    )
    args = [str(tmp_path / "out"), str(readme)]
    assert quoted.main(["check", *args]) == 1
    assert "rack/h.md" in capsys.readouterr().err
    assert quoted.main(["update", *args]) == 0
    assert "19.8 %" in readme.read_text() and "20.0" not in readme.read_text()
    assert quoted.main(["check", *args]) == 0


def test_repo_passages_quote_the_committed_benchmark_summary():
    """`repo:` passages read the repository's file: the peer benchmark's summary, which
    bench/bench_peer.py writes; the README must match it as committed."""
    quoted = _tool()
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    found = dict(quoted.passages(readme))
    name = "repo:bench/results/peer_summary.md"
    assert name in found
    text = (ROOT / "bench" / "results" / "peer_summary.md").read_text(encoding="utf-8")
    assert found[name] == (text if text.endswith("\n") else text + "\n")
    assert quoted.source(ROOT / "out", name) == ROOT / "bench" / "results" / "peer_summary.md"
    assert quoted.source(ROOT / "out", "rack/x.md") == ROOT / "out" / "rack" / "x.md"
