"""Every public function, class, method and property of gearcore is documented (issue 11).

Which objects: every module ``pkgutil.walk_packages`` finds under the ``gearcore``
package, except modules with a ``_``-prefixed component, ``gearcore.__main__`` and the
modules in :data:`NOT_YET_SWEPT`. In a module, an object is checked when its name does
not start with ``_`` and it is defined there (its ``__module__`` is that module: an
import is checked where it is defined). In such a class, the methods, classmethods,
staticmethods and properties defined in its own body whose names do not start with
``_`` are checked too.

The rules (numpy docstring style; a section is a title line underlined with dashes):

1. Every checked function, class, method and property has a non-empty docstring of its
   own: one inherited from a base class, or the ``Name(field, ...)`` line that
   ``dataclasses`` and ``typing.NamedTuple`` write for a class without one, is none.
2. A function or method with parameters besides ``self``/``cls`` has a ``Parameters``
   section naming each of them and nothing else. An entry line starts at the left
   margin, its names before `` : ``; several parameters may share one entry
   (``t_end, dt : float``); ``*args`` and ``**kwargs`` are written with their stars
   (``**simulate_kwargs``).
3. A function or method whose own body has ``return <value>`` (a value other than a
   literal ``None``) has a ``Returns`` section; one whose body yields has a ``Yields``
   section.

Properties are held to rule 1 only: their docstring describes the value. Units, shapes
and the exceptions raised are asked of every docstring too, but read by a reviewer:
they are prose, not patterns a test can check.
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import pkgutil
import re
import textwrap

import pytest

import gearcore

# Modules other engineers are editing while this sweep runs; the lead empties this set
# after merging them.
NOT_YET_SWEPT: set[str] = set()  # every public module is swept


def public_modules() -> list[str]:
    """Names of the modules the sweep checks, sorted."""
    names = []
    for info in pkgutil.walk_packages(gearcore.__path__, "gearcore."):
        parts = info.name.split(".")[1:]
        if any(p.startswith("_") for p in parts) or info.name in NOT_YET_SWEPT:
            continue
        names.append(info.name)
    return sorted(names)


def checked_objects(module) -> list[tuple[str, object]]:
    """``(qualified name, object)`` of every function, class, method and property the
    rules apply to in ``module``; methods are unwrapped to their functions."""
    out = []
    for attr, obj in sorted(vars(module).items()):
        if attr.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
            continue
        if inspect.isfunction(obj):
            out.append((f"{module.__name__}.{attr}", obj))
        elif inspect.isclass(obj):
            out.append((f"{module.__name__}.{attr}", obj))
            for name, member in vars(obj).items():
                if name.startswith("_"):
                    continue
                if isinstance(member, (staticmethod, classmethod)):
                    member = member.__func__
                if inspect.isfunction(member) or isinstance(member, property):
                    out.append((f"{module.__name__}.{attr}.{name}", member))
    return out


def sections(doc: str) -> dict[str, list[str]]:
    """The numpy sections of a cleaned docstring: title -> the lines under its underline."""
    lines = doc.splitlines()
    found: dict[str, list[str]] = {}
    current = None
    for i, line in enumerate(lines):
        underline = lines[i + 1] if i + 1 < len(lines) else ""
        if line.strip() and re.fullmatch(r"-{3,}", underline.strip()) and not line.startswith(" "):
            current = line.strip()
            found[current] = []
        elif current is not None and not re.fullmatch(r"-{3,}", line.strip()):
            found[current].append(line)
    return found


def documented_names(doc: str) -> list[str]:
    """Parameter names the ``Parameters`` section's entry lines give, stars kept."""
    names = []
    for line in sections(doc).get("Parameters", []):
        if not line.strip() or line[0].isspace():
            continue
        head = line.split(" : ", 1)[0]
        names += [n.strip() for n in head.split(",") if n.strip()]
    return names


def signature_names(func) -> list[str]:
    """The parameters a docstring must name: stars on ``*args``/``**kwargs``, without a
    leading ``self``/``cls``."""
    params = list(inspect.signature(func).parameters.values())
    if params and params[0].name in ("self", "cls"):
        params = params[1:]
    star = {inspect.Parameter.VAR_POSITIONAL: "*", inspect.Parameter.VAR_KEYWORD: "**"}
    return [star.get(p.kind, "") + p.name for p in params]


def body_outputs(func) -> tuple[bool, bool]:
    """``(returns a value, yields)`` from the function's own body (nested functions,
    lambdas and classes are theirs, not its)."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(inspect.unwrap(func))))
    node = tree.body[0]
    returns = yields = False
    stack = list(ast.iter_child_nodes(node))
    while stack:
        n = stack.pop()
        if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            continue
        if isinstance(n, ast.Return) and n.value is not None:
            returns |= not (isinstance(n.value, ast.Constant) and n.value.value is None)
        yields |= isinstance(n, (ast.Yield, ast.YieldFrom))
        stack.extend(ast.iter_child_nodes(n))
    return returns, yields


def own_doc(obj) -> str:
    """``obj``'s own docstring, cleaned; empty when it has none (``inspect.getdoc`` would
    return a base class's, and a dataclass or NamedTuple has its signature)."""
    doc = inspect.cleandoc(obj.__doc__ or "")
    if inspect.isclass(obj) and doc.startswith(obj.__name__ + "("):
        return ""
    return doc


def problems(name: str, obj) -> list[str]:
    """What ``obj`` (called ``name`` in messages) breaks of the rules, one line each."""
    doc = own_doc(obj)
    if not doc.strip():
        return [f"{name}: no docstring"]
    if inspect.isclass(obj) or isinstance(obj, property):
        return []
    out = []
    have = sections(doc)
    wanted = signature_names(obj)
    if wanted:
        if "Parameters" not in have:
            out.append(f"{name}: no Parameters section (parameters {', '.join(wanted)})")
        else:
            given = documented_names(doc)
            missing = [p for p in wanted if p not in given]
            extra = [p for p in given if p not in wanted]
            if missing:
                out.append(f"{name}: Parameters does not name {', '.join(missing)}")
            if extra:
                out.append(f"{name}: Parameters names {', '.join(extra)}, not parameters")
    returns, yields = body_outputs(obj)
    if returns and "Returns" not in have:
        out.append(f"{name}: returns a value but has no Returns section")
    if yields and "Yields" not in have:
        out.append(f"{name}: yields but has no Yields section")
    return out


@pytest.mark.parametrize("module_name", public_modules())
def test_public_objects_are_documented(module_name):
    module = importlib.import_module(module_name)
    found = [p for name, obj in checked_objects(module) for p in problems(name, obj)]
    assert not found, "\n".join(found)


def test_the_walk_covers_the_package():
    # A walk that found nothing would pass everything: the swept modules must be there,
    # the private and not-yet-swept ones must not.
    names = public_modules()
    for expected in (
        "gearcore.simulation.sweeps",
        "gearcore.gears.geometry",
        "gearcore.results.solution",
        "gearcore.units",
        "gearcore.studies",
        "gearcore.studies.clutch_stiffness",
    ):
        assert expected in names
    assert "gearcore._checks" not in names and "gearcore.__main__" not in names
    assert not NOT_YET_SWEPT & set(names)
    solution = importlib.import_module("gearcore.results.solution")
    checked = dict(checked_objects(solution))
    assert "gearcore.results.solution.Solution.plot_time" in checked
    assert "gearcore.results.solution.Solution.t" in checked  # a property
    assert not any(n.split(".")[-1].startswith("_") for n in checked)


# The rules themselves, on small functions made for them: each rule can fail.


def _undocumented(a):
    return a


def _prose_only(a, b=1.0):
    """Adds ``a`` and ``b``."""
    return a + b


def _shared_entry(t_end, dt, *args, **simulate_kwargs):
    """Run.

    Parameters
    ----------
    t_end, dt : float
        End time and output step, s.
    *args
        Positional extras.
    **simulate_kwargs
        Passed on.
    """


def _stale(a):
    """Scale.

    Parameters
    ----------
    a : float
        Value.
    b : float
        Gone from the signature.

    Returns
    -------
    float
        ``2 a``.
    """
    return 2 * a


def _no_returns(a):
    """Scale.

    Parameters
    ----------
    a : float
        Value; the text below the entry line, indented, is not an entry
        b : not a name
    """

    def inner():
        return 1  # the nested function's return, not this one's

    inner()
    return 2 * a


def _returns_none(a):
    """Check.

    Parameters
    ----------
    a : float
        Value.
    """
    if a < 0:
        return None
    return


def _generator(n):
    """Count.

    Parameters
    ----------
    n : int
        How many.

    Returns
    -------
    int
        Each count (a generator needs Yields, not Returns).
    """
    yield from range(n)


class _Holder:
    """A holder."""

    def scale(self, factor):
        """Multiply.

        Parameters
        ----------
        factor : float
            Multiplier, 1.
        """
        self.factor = factor

    @classmethod
    def make(cls):
        """A new holder.

        Returns
        -------
        _Holder
            Empty.
        """
        return cls()


@dataclasses.dataclass
class _Record:
    speed: float


class _Error(RuntimeError):
    pass


@pytest.mark.parametrize(
    "func, expected",
    [
        (_Record, ["f: no docstring"]),
        (_Error, ["f: no docstring"]),
        (_Holder, []),
        (_undocumented, ["f: no docstring"]),
        (
            _prose_only,
            [
                "f: no Parameters section (parameters a, b)",
                "f: returns a value but has no Returns section",
            ],
        ),
        (_shared_entry, []),
        (_stale, ["f: Parameters names b, not parameters"]),
        (_no_returns, ["f: returns a value but has no Returns section"]),
        (_returns_none, []),
        (_generator, ["f: yields but has no Yields section"]),
        (_Holder.scale, []),
        (_Holder.make, []),
    ],
)
def test_the_rules_catch_what_they_say(func, expected):
    assert problems("f", func) == expected


def test_missing_parameter_is_named():
    def f(x, *, window=None):
        """Do.

        Parameters
        ----------
        x : numpy.ndarray, shape (n,)
            Samples.
        """

    assert problems("f", f) == ["f: Parameters does not name window"]
