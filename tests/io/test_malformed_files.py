"""Malformed model, recording and solution files (issue #21): every kind raises the
documented ValueError, naming the file and the key (or member), never TypeError,
AttributeError, KeyError, OverflowError, RecursionError, zipfile's BadZipFile, ...; and
the CLI exits 2 on them with one message per problem and no traceback.

Each case below raised another exception type (or a ValueError without the file) before,
unless marked "kept"."""

from __future__ import annotations

import json
import os
import struct
import zipfile

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

import gearcore as gc
from gearcore.cli import main
from gearcore.io import model_file as mf

SCALE = int(os.environ.get("GEARCORE_FUZZ_SCALE", "1"))
G = "{ teeth = 20, module = 0.003, pressure_angle = 0.349, face_width = 0.02 }"
TWO = "[[dof]]\nname = 'a'\ninertia = 1.0\n[[dof]]\nname = 'b'\ninertia = 2.0\n"
MESH = (
    "[[element]]\nname = 'm'\nkind = 'gear_mesh'\npinion = 'a'\ngear = 'b'\n"
    "pair = {pinion = " + G + ", gear = " + G + "}\n"
)
RACK = (
    "[[element]]\nname = 'm'\nkind = 'rack_mesh'\ngear = 'a'\npair = {pinion = "
    + G
    + ", rack = {module = 0.003, pressure_angle = 0.349, face_width = 0.02}}\n"
)
HUGE = "1" + "0" * 400  # an integer beyond the float range (OverflowError in float())


# -- model files ------------------------------------------------------------------------
MODEL_CASES = {
    # text -> what the message must name (after the file name)
    "huge integer": (
        "[[dof]]\nname = 'a'\ninertia = " + HUGE + "\n",
        ":3: dof[0].inertia: integer <an integer of about 401 digits>",
    ),
    "huge integer in a list": (
        TWO + "[[load]]\nname = 'l'\nkind = 'load'\ndof = 'a'\n"
        "harmonics = [[1.0, " + HUGE + ", 0.0]]\n",
        "load[0].harmonics",
    ),
    "huge teeth": (
        TWO + MESH.replace("teeth = 20", "teeth = " + HUGE, 1),
        "element[0].pair: integer",
    ),
    "5000 digits": (
        "[[dof]]\nname = 'a'\ninertia = 1" + "0" * 5000 + "\n",
        ": not valid TOML: Exceeds the limit (4300 digits)",
    ),
    "array of numbers for [[dof]]": ("dof = [1, 2]\n", ": dof[0]: must be a table"),
    "a table as kind": (
        TWO + "[[element]]\nname = 's'\nkind = {x = 1}\na = 'a'\nstiffness = 1.0\n",
        ":9: element[0].kind: must be a string",
    ),
    "a list as a DOF": (
        TWO + "[[element]]\nname = 's'\nkind = 'spring'\na = ['a']\nstiffness = 1.0\n",
        ":10: element[0].a: must be a string",
    ),
    "a table as a load's DOF": (
        TWO + "[[load]]\nname = 'l'\nkind = 'load'\ndof = {a = 1}\n",
        ":10: load[0].dof: must be a string",
    ),
    "a table as a gear mesh DOF": (
        TWO + MESH.replace("pinion = 'a'", "pinion = {x = 1}"),
        ":10: element[0].pinion: must be a string",
    ),
    "a table as a rack mesh DOF": (
        TWO + RACK + "rack = {x = 1}\n",
        "element[0].rack: must be a string",
    ),
    "a table among extra_terms": (
        TWO + MESH + "extra_terms = [[{x = 1}, 1.0]]\n",
        ":13: element[0].extra_terms: extra_terms: a DOF name must be a string",
    ),
    "nested arrays": (
        "x = " + "[" * 2000 + "]" * 2000 + "\n",
        ": nesting of arrays and tables: 2000 levels",
    ),
    "nested inline tables": (
        "x = " + "{a = " * 2000 + "1" + "}" * 2000 + "\n",
        ": nesting of arrays and tables: 2000 levels",
    ),
    "an array as [simulation]": (
        "simulation = [1]\n" + TWO,
        ": simulation[0]: must be a table: write [simulation]",
    ),
    "[[simulation]]": (TWO + "[[simulation]]\nt_end = 1.0\n", ": simulation[0]: must be a table"),
    "a string as t_end": (
        TWO + "[simulation]\nt_end = 'long'\n",
        ":8: simulation[0].t_end: must be a number, got 'long'",
    ),
    "nan in [simulation]": (
        TWO + "[simulation]\ndt = nan\n",
        ":8: simulation[0].dt: must be finite",
    ),
    "nan (kept)": (
        "[[dof]]\nname = 'a'\ninertia = nan\n",
        ":3: dof[0].inertia: must be finite, got nan",
    ),
    "a string for a number (kept)": (
        "[[dof]]\nname = 'a'\ninertia = 'heavy'\n",
        "dof[0].inertia: inertia must be a real number",
    ),
    "a control character in a name": (
        '[[dof]]\nname = "a\\u0000b"\ninertia = 1.0\n',
        ":3: dof[0].inertia: name must not contain control characters (U+0000 at index 1)",
    ),
}


@pytest.mark.parametrize("case", list(MODEL_CASES))
def test_malformed_model_files_give_a_value_error_naming_file_and_key(case, tmp_path):
    text, expected = MODEL_CASES[case]
    with pytest.raises(ValueError) as info:
        mf.read_model(text, "bad.toml")
    msg = str(info.value)
    assert msg.startswith("bad.toml") and expected in msg, msg
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=f"^{path}"):
        gc.load_model(path)


def test_a_model_file_that_is_not_utf8_names_file_and_line(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(b"[[dof]]\nname = '\xe9'\ninertia = 1.0\n")  # was a bare UnicodeDecodeError
    with pytest.raises(ValueError, match=r"latin1.toml:2: not UTF-8 text \(byte 16"):
        gc.load_model(path)
    with pytest.raises(ValueError, match="cannot read"):
        gc.load_model(tmp_path)  # a folder


def test_problems_are_capped_at_100_with_a_count():
    text = "".join(f"[[dof]]\nname = 'd{i}'\ninertia = 1.0\ncolour = 'red'\n" for i in range(150))
    with pytest.raises(ValueError) as info:
        mf.read_model(text, "many.toml")
    lines = str(info.value).splitlines()
    assert len(lines) == 101 and lines[-1] == "many.toml: ... and 50 more problem(s)"


# -- NPZ recordings ---------------------------------------------------------------------
def _good_npz(path):
    rec = gc.Recording(
        {"a": np.sin(np.arange(100.0)), "b": np.cos(np.arange(100.0))}, 1000.0, units={"a": "m/s²"}
    )
    return rec.to_npz(path)


def _meta_npz(path, meta: str):
    np.savez(path, a=np.arange(10.0), fs=np.float64(10.0), __gearcore_recording__=np.array(meta))


def _member_npz(path, name: str, content: bytes):
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr(name, content)
        with zf.open("fs.npy", "w") as f:
            np.lib.format.write_array(f, np.float64(10.0))


def _corrupt(path, how: str):
    raw = bytearray(_good_npz(path).read_bytes())
    if how == "truncated":
        raw = raw[: len(raw) // 2]
    else:
        raw[len(raw) // 3] ^= 0xFF  # inside the first member's data: a CRC error
    path.write_bytes(bytes(raw))


NPZ_CASES = {
    "truncated": (lambda p: _corrupt(p, "truncated"), "not a readable NPZ file"),
    "a flipped bit": (
        lambda p: _corrupt(p, "flip"),
        "member 'a' is not a readable .npy array (\"Bad CRC-32",
    ),
    "not a zip": (lambda p: p.write_bytes(b"PK\x03\x04" + bytes(200)), "not a readable NPZ"),
    "a complex fs": (
        lambda p: np.savez(p, a=np.arange(10.0), fs=np.complex128(1 + 1j)),
        "'fs' must be a real scalar (Hz), got dtype complex128",
    ),
    "a string fs": (
        lambda p: np.savez(p, a=np.arange(10.0), fs=np.array("fast")),
        "'fs' must be a real scalar",
    ),
    "a complex channel": (
        lambda p: np.savez(p, a=np.arange(10.0) + 1j, fs=np.float64(10.0)),
        "array 'a' must be one-dimensional and numeric (integer or float), got dtype complex128",
    ),
    "metadata a list": (
        lambda p: _meta_npz(p, "[1, 2]"),
        "'__gearcore_recording__' must be a JSON object",
    ),
    "units a list": (
        lambda p: _meta_npz(p, '{"units": [1]}'),
        "__gearcore_recording__.units must be an object of unit strings",
    ),
    "t0 null": (
        lambda p: _meta_npz(p, '{"t0": null}'),
        "__gearcore_recording__.t0 must be a number (s), got None",
    ),
    "metadata not an object": (
        lambda p: _meta_npz(p, '{"metadata": [1]}'),
        "__gearcore_recording__.metadata must be an object",
    ),
    "metadata nested 100 000 deep": (
        lambda p: _meta_npz(p, "[" * 100_000 + "]" * 100_000),
        "'__gearcore_recording__' is nested too deeply",
    ),
    "metadata not JSON": (
        lambda p: _meta_npz(p, "{units"),
        "'__gearcore_recording__' is not valid JSON",
    ),
    "a member that is not .npy": (
        lambda p: _member_npz(p, "notes.txt", b"hello"),
        "member 'notes.txt' is not a .npy array",
    ),
    "a garbled .npy header": (
        lambda p: _member_npz(p, "a.npy", b"\x93NUMPY\x01\x00\x10\x00{'descr': '<f8',}   \n"),
        "member 'a' has a malformed .npy header",
    ),
    "a .npy without data": (
        lambda p: _member_npz(p, "a.npy", b"hello"),
        "member 'a' is not a readable .npy array",
    ),
    "Python objects (kept)": (
        lambda p: np.savez(p, a=np.array([{"x": 1}, None], dtype=object), fs=np.float64(10.0)),
        "array 'a' holds Python objects (dtype object); they are never unpickled",
    ),
    "zero samples": (
        lambda p: np.savez(p, a=np.zeros(0), fs=np.float64(10.0)),
        "channel 'a' must be one-dimensional with at least 2 samples",
    ),
    "no channels": (lambda p: np.savez(p, fs=np.float64(10.0)), "no channel arrays"),
}


@pytest.mark.parametrize("case", list(NPZ_CASES))
def test_malformed_npz_recordings_give_a_value_error_naming_file_and_member(case, tmp_path):
    make, expected = NPZ_CASES[case]
    path = tmp_path / "rec.npz"
    make(path)
    with pytest.raises(ValueError) as info:
        gc.read_recording(path)
    msg = str(info.value)
    assert msg.startswith(str(path)) and expected in msg, msg


def test_npz_members_are_never_unpickled(tmp_path, monkeypatch):
    import pickle

    monkeypatch.setattr(pickle, "loads", lambda *a, **k: pytest.fail("unpickled"))
    monkeypatch.setattr(pickle, "load", lambda *a, **k: pytest.fail("unpickled"))
    path = tmp_path / "obj.npz"
    np.savez(path, a=np.array([object()] * 3, dtype=object), fs=np.float64(10.0))
    with pytest.raises(ValueError, match="never unpickled"):
        gc.read_recording(path)


# -- WAV recordings ---------------------------------------------------------------------
def _wav(path, *, channels=1, bits=16, data=b"\0" * 40, block_align=None, body=None):
    align = channels * bits // 8 if block_align is None else block_align
    chunk = struct.pack("<HHIIHH", 1, channels, 1000, 1000 * align, align, bits)
    if body is None:
        body = (
            b"WAVEfmt "
            + struct.pack("<I", 16)
            + chunk
            + b"data"
            + struct.pack("<I", len(data))
            + data
        )
    path.write_bytes(b"RIFF" + struct.pack("<I", len(body)) + body)


WAV_CASES = {
    "zero channels": (lambda p: _wav(p, channels=0), "0 channels, block align 0 bytes"),
    "block align 0": (lambda p: _wav(p, block_align=0), "block align 0 bytes"),
    "0 bits": (lambda p: _wav(p, bits=0, block_align=2), "0 bits per sample"),
    "3 channels in 2 bytes": (
        lambda p: _wav(p, channels=3, block_align=2),
        "3 channels, block align 2 bytes",
    ),
    "a cut fmt chunk": (
        lambda p: p.write_bytes(b"RIFF\x24\0\0\0WAVEfmt \x10\0\0\0\x01\0\x01\0"),
        "fmt chunk of 16 bytes",
    ),
    "no fmt chunk": (lambda p: p.write_bytes(b"RIFF\x04\0\0\0WAVE"), "no fmt chunk"),
    "a chunk past the end": (
        lambda p: _wav(
            p,
            body=b"WAVEfmt "
            + struct.pack("<IHHIIHH", 16, 1, 1, 1000, 2000, 2, 16)
            + b"junk"
            + struct.pack("<I", 2**32 - 1),
        ),
        "no data chunk",
    ),
    "no samples": (
        lambda p: _wav(p, data=b""),
        "channel 'ch0' must be one-dimensional with at least 2 samples",
    ),
    "not RIFF (kept)": (
        lambda p: p.write_bytes(b"hello world" * 10),
        "not a WAV file (no RIFF/RIFX/RF64 WAVE header)",
    ),
}


@pytest.mark.parametrize("case", list(WAV_CASES))
def test_malformed_wav_files_give_a_value_error_naming_the_file(case, tmp_path):
    make, expected = WAV_CASES[case]
    path = tmp_path / "rec.wav"
    make(path)
    with pytest.raises(ValueError) as info:
        gc.read_recording(path)
    msg = str(info.value)
    assert msg.startswith(str(path)) and expected in msg, msg


def test_wav_options_of_the_wrong_type_give_a_value_error(tmp_path):
    path = tmp_path / "ok.wav"
    _wav(path)
    with pytest.raises(ValueError, match="full_scale of 'ch0' must be a real number, got None"):
        gc.read_recording(path, full_scale={"ch0": None})  # was a TypeError


# -- saved solutions --------------------------------------------------------------------
@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    m = gc.Model()
    m.add_inertia("a", 1.0)
    m.add_inertia("b", 1.0)
    m.add_spring("s", "a", "b", stiffness=10.0)
    m.add_clearance("c", "a", "b", stiffness=1e3, backlash=0.01)
    m.set_initial("a", velocity=1.0)
    sol = gc.simulate(m, t_end=0.1, dt=0.01)
    path = sol.save(tmp_path_factory.mktemp("sol") / "sol.npz")
    data = dict(np.load(path))
    return path, data, json.loads(str(data["meta"]))


def _variant(data, new_meta, **changes):
    out = dict(data)
    if new_meta is not None:
        out["meta"] = np.array(json.dumps(new_meta))
    for key, value in changes.items():
        if value is None:
            out.pop(key)
        else:
            out[key] = value
    return out


def _without(meta, key):
    return {k: v for k, v in meta.items() if k != key}


SOLUTION_CASES = {
    "meta a list": (
        lambda d, m: _variant(d, None, meta=np.array("[1]")),
        "'meta' must be a JSON object",
    ),
    "meta without dof_names": (
        lambda d, m: _variant(d, _without(m, "dof_names")),
        "meta has no 'dof_names'",
    ),
    "meta without stats": (lambda d, m: _variant(d, _without(m, "stats")), "meta has no 'stats'"),
    "dof_names a number": (
        lambda d, m: _variant(d, {**m, "dof_names": 5}),
        "meta.dof_names must be a list of DOF names, got 5",
    ),
    "stats a list": (
        lambda d, m: _variant(d, {**m, "stats": [1]}),
        "meta.stats must be an object of numbers",
    ),
    "oversample 0": (
        lambda d, m: _variant(d, {**m, "oversample": 0}),
        "meta.oversample must be an integer >= 1",
    ),
    "meta nested deeply": (
        lambda d, m: _variant(d, None, meta=np.array("[" * 10**5 + "]" * 10**5)),
        "'meta' is nested too deeply",
    ),
    "times as strings": (
        lambda d, m: _variant(d, m, t=np.array(["a"] * 11)),
        "'t' must be a 1-D float array, got dtype <U1",
    ),
    "a channel of the wrong shape": (
        lambda d, m: _variant(d, m, velocity=np.zeros(3)),
        "'velocity' must be a float array of shape (2, 11)",
    ),
    "an event of an unknown element": (
        lambda d, m: _variant(d, m, event_element=np.full(d["event_t"].shape, 99, dtype=np.int32)),
        "event_element[0] = 99 is not an element index",
    ),
    "names unlike the model's": (
        lambda d, m: _variant(d, {**m, "dof_names": ["x", "y"]}),
        "meta names DOFs ['x', 'y']",
    ),
    "the model missing (kept)": (
        lambda d, m: _variant(d, m, model=None),
        "not a gearcore solution file (missing ['model'])",
    ),
    "a broken model": (
        lambda d, m: _variant(d, m, model=np.array("[[dof]]\nname = 1\n")),
        "[model]:2: dof[0].name: must be a string",
    ),
}


@pytest.mark.parametrize("case", list(SOLUTION_CASES))
def test_malformed_solution_files_give_a_value_error_naming_file_and_member(case, saved, tmp_path):
    _, data, meta = saved
    make, expected = SOLUTION_CASES[case]
    path = tmp_path / "bad.npz"
    np.savez(path, **make(data, meta))
    with pytest.raises(ValueError) as info:
        gc.load_solution(path)
    msg = str(info.value)
    assert msg.startswith(str(path)) and expected in msg, msg


@pytest.mark.parametrize("how", ["truncated", "flip", "npy", "missing"])
def test_unreadable_solution_files_give_a_value_error(how, saved, tmp_path):
    good, _, _ = saved
    path = tmp_path / "bad.npz"
    raw = bytearray(good.read_bytes())
    if how == "truncated":
        path.write_bytes(bytes(raw[: len(raw) // 2]))  # was zipfile.BadZipFile
    elif how == "flip":
        raw[len(raw) // 2] ^= 0xFF  # was BadZipFile (CRC)
        path.write_bytes(bytes(raw))
    elif how == "npy":
        np.save(path.with_suffix(".npy"), np.arange(3))  # was a TypeError
        path = path.with_suffix(".npy")
    with pytest.raises(ValueError, match=f"^{path}"):
        gc.load_solution(path)
    assert gc.load_solution(good).success


# -- the CLI ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kind, case",
    [
        ("model", "huge integer"),
        ("model", "nested arrays"),
        ("model", "a table as kind"),
        ("npz", "a flipped bit"),
        ("npz", "metadata a list"),
        ("wav", "zero channels"),
        ("wav", "no fmt chunk"),
    ],
)
def test_cli_exits_2_on_malformed_files(kind, case, tmp_path, capsys):
    if kind == "model":
        path = tmp_path / "bad.toml"
        path.write_text(MODEL_CASES[case][0])
        args = ["modal", str(path)]
    else:
        path = tmp_path / f"bad.{kind}"
        (NPZ_CASES if kind == "npz" else WAV_CASES)[case][0](path)
        args = ["analyze", str(path), "--out", str(tmp_path / "out")]
        if kind == "npz":
            args[2:2] = ["--fs", "10"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"gearcore: error: {path}") and "Traceback" not in err, err


# -- fuzz: mutated model files ----------------------------------------------------------
def _base_text() -> str:
    from gearcore.presets.gear_pair import gear_pair_6dof

    m = gear_pair_6dof(defects=[gc.gears.ToothDefect("pinion", 0, 0.004)])
    m.add_inertia("drive", 1.0)
    m.prescribe("drive", speed=50.0, harmonics=[(100.0, 1e-4, 0.5)])
    m.add_clutch_damper(
        "clutch", "drive", "pinion", drive_stages=[(0.1, 50.0), (0.3, 800.0)], hysteresis=0.5
    )
    m.add_angle_load("engine", "pinion", reference="drive", mean=0.1, orders=[(2.0, 0.3, 0.1)])
    return mf.to_toml(m, {"t_end": 0.01, "dt": 1e-4})


BASE = _base_text()
LINES = BASE.split("\n")
VALUE_LINES = [i for i, line in enumerate(LINES) if " = " in line]
HOSTILE = [
    "'x'",
    '""',
    "{a = 1}",
    "{}",
    "[]",
    "[1, 2]",
    "[[1.0]]",
    "[[[1.0, 2.0, 3.0]]]",
    HUGE,
    "-" + HUGE,
    "1" + "0" * 5000,
    "nan",
    "inf",
    "-inf",
    "true",
    "1979-05-27",
    "1e308",
    "-1",
    "0",
    "9223372036854775808",
    "1e9",
    '"a\\u0000b"',
    '"../x"',
    "[" * 40 + "]" * 40,
    "{pinion = 1}",
    '"drive"',
    '["drive", "gear"]',
]


@settings(max_examples=100 * SCALE)
@given(
    edits=hs.lists(
        hs.one_of(
            hs.tuples(hs.just("value"), hs.sampled_from(VALUE_LINES), hs.sampled_from(HOSTILE)),
            hs.tuples(hs.just("delete"), hs.integers(0, len(LINES) - 1), hs.just("")),
            hs.tuples(hs.just("duplicate"), hs.integers(0, len(LINES) - 1), hs.just("")),
            hs.tuples(
                hs.just("insert"),
                hs.integers(0, len(BASE)),
                hs.sampled_from(list("[]{}=.,'\"#\n\\")),
            ),
            hs.tuples(hs.just("truncate"), hs.integers(0, len(BASE)), hs.just("")),
        ),
        min_size=1,
        max_size=4,
    )
)
def test_mutated_model_files_give_a_model_or_a_value_error(tmp_path_factory, edits):
    # Only ValueError (naming the source) may come out; and then the CLI exits 2.
    lines = list(LINES)
    text = None
    for op, at, value in edits:
        if text is not None:  # a character-level edit happened: continue on the text
            lines = text.split("\n")
            text = None
        if not lines:
            break
        at = min(at, len(lines) - 1)
        if op == "value" and " = " in lines[at]:
            lines[at] = lines[at].split(" = ")[0] + " = " + value
        elif op == "delete":
            del lines[at]
        elif op == "duplicate":
            lines.insert(at, lines[at])
        elif op in ("insert", "truncate"):
            joined = "\n".join(lines)
            pos = min(int(at), len(joined))
            text = joined[:pos] + value + (joined[pos:] if op == "insert" else "")
    text = text if text is not None else "\n".join(lines)
    try:
        mf.read_model(text, "fuzz.toml")
    except ValueError as exc:
        assert str(exc).startswith("fuzz.toml"), str(exc)
    else:
        return
    path = tmp_path_factory.mktemp("fuzz") / "fuzz.toml"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    assert main(["modal", str(path)]) == 2
