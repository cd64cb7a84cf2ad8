"""Numbers quoted in README.md come from files the main job writes.

A quoted passage sits between two markers that name the file it is copied from,
relative to the main job's output folder:

    <!-- quoted: rack/rack_headline.md -->
    ...the file's text, verbatim...
    <!-- /quoted -->

A name starting ``repo:`` is a file in the repository instead (``repo:bench/results/
peer_summary.md``: what a benchmark wrote and was committed with), read from there.

    python tools/quoted.py check OUT [README.md]    fail if a passage differs from OUT/<file>
    python tools/quoted.py update OUT [README.md]   rewrite the passages from OUT

`.ci/run` checks the README against the main job it has just run, so a quoted figure
that the code no longer produces fails CI; `tests/test_quoted.py` checks the markers.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PATTERN = re.compile(r"<!-- quoted: (?P<file>[^ ]+) -->\n(?P<text>.*?)<!-- /quoted -->", re.S)


def passages(readme: str) -> list[tuple[str, str]]:
    """(file, quoted text) of every passage, in order."""
    return [(m["file"], m["text"]) for m in PATTERN.finditer(readme)]


def source(out: Path, name: str) -> Path:
    """The file a passage quotes: ``repo:<path>`` in the repository, else in ``out``."""
    return ROOT / name[len("repo:") :] if name.startswith("repo:") else out / name


def updated(readme: str, out: Path) -> str:
    """The README with every passage replaced by its file's current text."""

    def fill(m: re.Match) -> str:
        text = source(out, m["file"]).read_text(encoding="utf-8")
        if not text.endswith("\n"):
            text += "\n"
        return f"<!-- quoted: {m['file']} -->\n{text}<!-- /quoted -->"

    return PATTERN.sub(fill, readme)


def main(argv: list[str]) -> int:
    if len(argv) not in (2, 3) or argv[0] not in ("check", "update"):
        print(__doc__, file=sys.stderr)
        return 2
    out = Path(argv[1])
    readme_path = Path(argv[2]) if len(argv) == 3 else ROOT / "README.md"
    readme = readme_path.read_text(encoding="utf-8")
    if not passages(readme):
        print(f"{readme_path}: no quoted passages", file=sys.stderr)
        return 1
    new = updated(readme, out)
    if argv[0] == "update":
        readme_path.write_text(new, encoding="utf-8")
        print(f"updated {len(passages(new))} passage(s) of {readme_path} from {out}")
        return 0
    stale = [f for (f, a), (_, b) in zip(passages(readme), passages(new)) if a != b]
    if stale:
        print(
            f"{readme_path}: quoted passages differ from what the main job wrote into "
            f"{out}: {stale}; run `python tools/quoted.py update {out}` and review the diff",
            file=sys.stderr,
        )
        return 1
    print(f"{readme_path}: {len(passages(readme))} quoted passage(s) match {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
