"""Hostile files (issue #21): the sizes a model, recording or solution file asks for
are checked against :mod:`gearcore.limits` before anything is allocated, and refused with
a ValueError naming the file, the field and the limit. (Malformed files:
test_malformed_files.py; names and CLI outputs: test_names_and_outputs.py.)

The size bombs are tested with small overridden limits (cheap), and once each at the
default limits in a subprocess under a 3 GB address-space limit (a regression there
fails with MemoryError or the timeout instead of taking the machine's memory).
"""

from __future__ import annotations

import math
import struct
import subprocess
import sys
import textwrap
import time
import zipfile

import numpy as np
import pytest

import gearcore as gc
from gearcore import limits
from gearcore.io import model_file as mf

G = "{ teeth = 20, module = 0.003, pressure_angle = 0.349, face_width = 0.02 }"
TWO = "[[dof]]\nname = 'a'\ninertia = 1.0\n[[dof]]\nname = 'b'\ninertia = 2.0\n"


def _gear_file(teeth: str) -> str:
    """The 316-byte model file of the issue: a gear mesh with ``teeth`` pinion teeth."""
    return textwrap.dedent(f"""\
        [[dof]]
        name = "p"
        inertia = 1e-4

        [[dof]]
        name = "g"
        inertia = 1e-3

        [[element]]
        name = "mesh"
        kind = "gear_mesh"
        pinion = "p"
        gear = "g"
        pair = {{ pinion = {{ teeth = {teeth}, module = 0.003, pressure_angle = 0.349, face_width = 0.02 }}, gear = {{ teeth = 40, module = 0.003, pressure_angle = 0.349, face_width = 0.02 }} }}
        """)


def _wav(
    path,
    *,
    channels=1,
    rate=1000,
    bits=16,
    fmt=1,
    data=b"\0" * 40,
    data_size=None,
    block_align=None,
    riff=b"RIFF",
    extra=b"",
):
    """A WAV file with any header fields (to write the malformed ones)."""
    align = channels * bits // 8 if block_align is None else block_align
    chunk = struct.pack("<HHIIHH", fmt, channels, rate, rate * align, align, bits)
    size = len(data) if data_size is None else data_size
    body = (
        b"WAVEfmt "
        + struct.pack("<I", len(chunk))
        + chunk
        + extra
        + b"data"
        + struct.pack("<I", size)
        + data
    )
    path.write_bytes(riff + struct.pack("<I", len(body)) + body)
    return path


def _npy_member(zf, name, header: str, data: bytes = b""):
    """A .npy member with a hand-written header (padded as numpy pads it)."""
    header += " " * (63 - (len(header) + 10) % 64) + "\n"
    zf.writestr(
        name + ".npy",
        b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode("latin1") + data,
    )


# -- the limits -------------------------------------------------------------------------
def test_limits_defaults_override_and_set():
    lim = limits.get()
    assert (lim.max_teeth, lim.max_toml_depth, lim.max_channels) == (100_000, 32, 65_535)
    assert lim.max_model_file_bytes == 16 * 2**20 and lim.max_data_bytes == 4_000_000_000
    with limits.override(max_teeth=10) as inside:
        assert inside.max_teeth == 10 == limits.get().max_teeth
        with pytest.raises(ValueError, match=r"teeth: 11 is above the limit max_teeth = 10"):
            gc.gears.Gear(11, 1e-3, 0.35, 0.01)
    assert limits.get() == lim  # restored after the block
    previous = gc.set_limits(max_channels=7)
    try:
        assert previous == lim and limits.get().max_channels == 7
    finally:
        gc.set_limits(**previous.as_dict())
    assert limits.get() == lim
    for bad in ({"max_teeth": 0}, {"max_teeth": 1.5}, {"max_teeth": True}, {"max_legs": 4}):
        with pytest.raises(ValueError, match="max_"):
            gc.set_limits(**bad)
    assert limits.get() == lim


# -- size bombs, small limits -----------------------------------------------------------
def test_teeth_are_refused_before_the_core_allocates_them(tmp_path):
    path = tmp_path / "teeth.toml"
    path.write_text(_gear_file("5000"))
    with limits.override(max_teeth=1000):
        with pytest.raises(ValueError) as info:
            gc.load_model(path)
        msg = str(info.value)
        assert str(path) in msg and "pair.pinion: teeth: 5000" in msg and "max_teeth = 1000" in msg
        m = gc.Model()
        m.add_inertia("p", 1e-4)
        m.add_inertia("g", 1e-3)
        period = 2 * math.pi / 5000
        with pytest.raises(ValueError, match=r"teeth\[0\]: 5000 is above the limit max_teeth"):
            m.add_gear_mesh(
                "mesh",
                "p",
                "g",
                base_radii=(0.01, 0.02),
                teeth=(5000, 40),
                stiffness=gc.gears.PairStiffness(period, [0.0, period], [[1e8, 0, 0, 0]]),
            )
    assert gc.load_model(path).elements == ["mesh"]  # within the default limit


def test_rack_errors_far_apart_are_refused_before_one_error_per_tooth(tmp_path):
    # Two pitch deviations a billion teeth apart were 8 GB of per-tooth errors.
    pair = (
        "{pinion = " + G + ", rack = {module = 0.003, pressure_angle = 0.349, face_width = 0.02}}"
    )
    text = (
        TWO
        + "[[element]]\nname = 'm'\nkind = 'rack_mesh'\ngear = 'a'\npair = "
        + pair
        + "\nerrors = {pitch = 0.009424777960769379, pitch_deviations = [[0, 1e-5], "
        "[1000000000, 1e-5]]}\n"
    )
    with pytest.raises(
        ValueError,
        match=r"rack.toml:7: element\[0\]: rack mesh 'm': pitch_deviations: the deviated "
        r"rack teeth 0\.\.1000000000 need 1000000003 per-pair errors, "
        r"above the limit max_teeth",
    ):
        mf.read_model(text, "rack.toml")


def test_defect_tooth_beyond_the_core_integer_is_a_value_error():
    pair = gc.gears.GearPair(
        gc.gears.Gear(20, 3e-3, 0.349, 0.02), gc.gears.Gear(31, 3e-3, 0.349, 0.02)
    )
    m = gc.Model()
    m.add_inertia("p", 2e-4)
    m.add_inertia("g", 7e-4)
    with pytest.raises(ValueError, match=r"defects\[0\]: tooth must lie in \[0, 19\]"):
        m.add_gear_mesh(
            "mesh",
            "p",
            "g",
            pair=pair,  # was a pybind11 TypeError
            defects=[gc.gears.ToothDefect("pinion", 2**70, 0.004)],
        )


def test_dotted_keys_and_nesting_are_refused_before_tomllib():
    with limits.override(max_toml_depth=8):
        with pytest.raises(
            ValueError,
            match=r"d.toml: a dotted key: 9 parts is above the "
            r"limit max_toml_depth = 8",
        ):
            mf.read_model("a.b.c.d.e.f.g.h.i = 1\n", "d.toml")
        mf.read_model('[[dof]]\nname = "a.b.c.d.e.f.g.h.i.j"\ninertia = 1.0\n')  # a string
        with pytest.raises(ValueError, match="nesting of arrays and tables: 9 levels"):
            mf.read_model("x = " + "[" * 9 + "]" * 9 + "\n", "n.toml")
        mf.read_model("# [[[[[[[[[[[[\n[[dof]]\nname = '[[[[[[[[[['\ninertia = 1.0\n")
    # The issue's 40 KB key took 20 s and 5 GB inside tomllib (8 s, 1.6 GB here); refused
    # at once now (the pre-scan is linear: 0.003 s here, so 2 s is a wide margin on a
    # loaded machine).
    start = time.perf_counter()
    with pytest.raises(ValueError, match="a dotted key: 20001 parts"):
        mf.read_model("a" + ".a" * 20_000 + " = 1\n", "d.toml")
    assert time.perf_counter() - start < 2.0
    # tomllib recursed into a RecursionError on these.
    for text in ("x = " + "[" * 3000 + "]" * 3000, "x = " + "{a = " * 3000 + "1" + "}" * 3000):
        with pytest.raises(ValueError, match="n.toml: nesting of arrays and tables: 3000"):
            mf.read_model(text + "\n", "n.toml")


def test_prescan_reads_strings_and_comments_as_toml_does():
    # Brackets and dots inside strings and comments are not structure; a multi-line
    # string may end in extra quotes. What follows it is still scanned.
    text = (
        '[[dof]]\nname = """a.b.c.d.e.f.g.h.i.j [[[[[[[[[["""""\ninertia = 1.0 # [[[[[[\n'
        "[[dof]]\nname = '''x.y.z.w.v.u.t.s.r.q'''\ninertia = 2.0\n"
        '[[dof]]\nname = "q\\"[[[[[[[[[[[.a.a.a.a.a.a.a.a.a"\ninertia = 3.0\n'
    )
    with limits.override(max_toml_depth=8):
        m, _ = mf.read_model(text)
        assert m.dofs[0] == 'a.b.c.d.e.f.g.h.i.j [[[[[[[[[[""' and len(m.dofs) == 3
        hidden = 'x = """q"""", y = 1}\nz.z.z.z.z.z.z.z.z = 1\n'  # not swallowed
        with pytest.raises(ValueError, match="a dotted key: 9 parts"):
            mf.read_model(hidden)


def test_model_file_size_is_checked_before_reading(tmp_path):
    path = tmp_path / "big.toml"
    path.write_text("[[dof]]\nname = 'a'\ninertia = 1.0\n" + "# padding\n" * 200)
    size = path.stat().st_size
    assert size == 2033
    with limits.override(max_model_file_bytes=1000):
        with pytest.raises(
            ValueError,
            match=r"big.toml: the model file: 2033 bytes is above "
            r"the limit max_model_file_bytes = 1000 bytes",
        ):
            gc.load_model(path)
        with pytest.raises(ValueError, match="2033 characters is above"):
            mf.read_model(path.read_text(), "text")
    assert gc.load_model(path).dofs == ["a"]


def _npz_of_zeros(path, n):
    np.savez_compressed(path, acc=np.zeros(n), fs=np.float64(1000.0))
    return path


def test_npz_sizes_come_from_the_headers_before_anything_is_loaded(tmp_path, monkeypatch):
    # 10**6 zeros compress to 8 KB; read with a 1 MB budget, refused from the header.
    path = _npz_of_zeros(tmp_path / "bomb.npz", 10**6)
    assert path.stat().st_size < 20_000
    monkeypatch.setattr(
        np.lib.format, "read_array", lambda *a, **k: pytest.fail("an array was loaded")
    )
    with limits.override(max_data_bytes=10**6):
        with pytest.raises(
            ValueError,
            match=r"bomb.npz: array 'acc' \(shape \(1000000,\), "
            r"float64;.*\): 8000000 bytes is above the limit "
            r"max_data_bytes = 1000000 bytes",
        ):
            gc.read_recording(path)
    sol = gc.simulate(gc.presets.rattle_benchmark("R2"), t_end=0.02, dt=1e-5)
    saved = sol.save(tmp_path / "sol")  # ~0.5 MB of arrays
    with limits.override(max_data_bytes=10**5):
        with pytest.raises(ValueError, match="sol.npz: array .* max_data_bytes"):
            gc.load_solution(saved)
    monkeypatch.undo()
    assert len(gc.read_recording(path)) == 10**6
    assert len(gc.load_solution(saved).t) == len(sol.t)


def test_npz_header_claiming_more_than_the_member_holds_is_refused(tmp_path, monkeypatch):
    # numpy allocates what the header claims before reading: 8 GB here, for 40 bytes.
    path = tmp_path / "liar.npz"
    with zipfile.ZipFile(path, "w") as zf:
        _npy_member(
            zf,
            "acc",
            "{'descr': '<f8', 'fortran_order': False, 'shape': (1000000000,), }",
            b"\0" * 40,
        )
        with zf.open("fs.npy", "w") as f:
            np.lib.format.write_array(f, np.float64(10.0))
    with pytest.raises(
        ValueError,
        match=r"liar.npz: array 'acc'.* is above the limit "
        r"max_data_bytes",
    ):
        gc.read_recording(path)
    with limits.override(max_data_bytes=10**10):
        with pytest.raises(
            ValueError,
            match=r"liar.npz: array 'acc' is truncated: its header "
            r"claims 8000000000 bytes of data, the member "
            r"holds 40",
        ):
            gc.read_recording(path)


def test_npz_member_count_is_limited(tmp_path):
    path = tmp_path / "many.npz"
    np.savez(path, fs=np.float64(10.0), **{f"c{i}": np.zeros(4) for i in range(20)})
    with limits.override(max_channels=4):
        with pytest.raises(
            ValueError, match="many.npz: arrays: 21 is above the limit max_channels = 4"
        ):
            gc.read_recording(path)
    assert len(gc.read_recording(path).channels) == 20


def test_wav_channels_and_size_are_checked_before_the_samples_are_read(tmp_path):
    path = _wav(tmp_path / "eight.wav", channels=8, data=b"\0" * 16 * 10)
    with limits.override(max_channels=4):
        with pytest.raises(
            ValueError, match="eight.wav: channels: 8 is above the limit max_channels = 4"
        ):
            gc.read_recording(path)
    with limits.override(max_data_bytes=300):  # 10 samples x 8 channels x 8 bytes = 640
        with pytest.raises(
            ValueError,
            match=r"eight.wav: 8 channel\(s\) as float64: 640 "
            r"bytes is above the limit max_data_bytes",
        ):
            gc.read_recording(path)
        assert len(gc.read_recording(path, channels=[0, 1]).channels) == 2  # 160 bytes
    assert len(gc.read_recording(path).channels) == 8


def test_wav_claiming_4_gb_in_a_small_file_reads_what_is_there(tmp_path):
    import tracemalloc

    # scipy sized np.fromfile by the data chunk's claim: 4 GB (virtual) for 40 bytes.
    path = _wav(tmp_path / "claims.wav", data=struct.pack("<20h", *range(20)), data_size=2**32 - 2)
    tracemalloc.start()
    try:
        rec = gc.read_recording(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 50e6, peak  # numpy reports its allocations to tracemalloc
    np.testing.assert_array_equal(rec["ch0"], np.arange(20) / 32768.0)
    odd = _wav(tmp_path / "odd.wav", data=struct.pack("<20h", *range(20)) + b"\1")
    assert len(gc.read_recording(odd)) == 20  # a trailing half sample is dropped


def test_reading_a_wav_is_linear_in_its_channels(tmp_path):
    # 65 535 channels (the format's maximum; 8-bit, so the block fits its 16-bit field),
    # 4 samples: ~1.5 s here; the quadratic reader (a list.index per channel) took ~45 s.
    c = 65_535
    path = _wav(tmp_path / "wide.wav", channels=c, bits=8, data=b"\x80" * (4 * c))
    start = time.perf_counter()
    rec = gc.read_recording(path)
    elapsed = time.perf_counter() - start
    assert len(rec.channels) == c and len(rec) == 4
    assert elapsed < 20.0, elapsed
    start = time.perf_counter()
    names = [f"n{i}" for i in range(c)]
    rec = gc.Recording.from_wav(path, names=names, channels=names[::-1][:30_000])
    assert rec.channels[0] == f"n{c - 1}" and time.perf_counter() - start < 20.0


BOMBS = r"""
import resource, sys, time, numpy as np, gearcore as gc
resource.setrlimit(resource.RLIMIT_AS, (3 * 2**30, 3 * 2**30))
tmp = sys.argv[1]
def refused(label, fn, *words):
    start = time.perf_counter()
    try:
        fn()
    except ValueError as exc:
        assert all(w in str(exc) for w in words), (label, str(exc))
        print(label, "refused in %.2f s" % (time.perf_counter() - start))
    else:
        raise AssertionError(label + " was accepted")
refused("teeth", lambda: gc.load_model(tmp + "/teeth.toml"), "teeth: 1000000000", "max_teeth")
refused("dotted", lambda: gc.io.model_file.read_model("a" + ".a" * 20000 + " = 1\n"), "max_toml_depth")
refused("npz", lambda: gc.read_recording(tmp + "/bomb.npz"), "max_data_bytes")
refused("zero", lambda: gc.load_model("/dev/zero"), "max_model_file_bytes")
"""


def test_the_issue_bombs_at_the_default_limits(tmp_path):
    # The issue's files at the default limits, in a child process that may use 3 GB of
    # address space: before the limits they took ~15 GB (teeth), 5 GB and 20 s (dotted
    # key), and /dev/zero was read until memory ran out. The NPZ claims 1.2e9 float64
    # samples (9.6 GB, what numpy allocated from the header) in a 1 MB member.
    teeth = _gear_file("1e9")
    assert len(teeth.encode()) == 316
    (tmp_path / "teeth.toml").write_text(teeth)
    with zipfile.ZipFile(tmp_path / "bomb.npz", "w", zipfile.ZIP_DEFLATED) as zf:
        _npy_member(
            zf,
            "acc",
            "{'descr': '<f8', 'fortran_order': False, 'shape': (1200000000,), }",
            bytes(2**20),
        )
        with zf.open("fs.npy", "w") as f:
            np.lib.format.write_array(f, np.float64(1000.0))
    run = subprocess.run(
        [sys.executable, "-c", BOMBS, str(tmp_path)], capture_output=True, text=True, timeout=120
    )
    assert run.returncode == 0, run.stderr[-3000:]
    assert run.stdout.count("refused") == 4, run.stdout
