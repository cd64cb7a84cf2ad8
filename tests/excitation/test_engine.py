"""Engine torque from cylinder pressure and reciprocating inertia: closed forms of the
cycle (first-law work, polytropes), cancellation of orders between cylinders, symmetry of
the motored engine, Parseval, and the firing angles."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gearcore as gc
from gearcore.excitation import (
    Engine,
    PressureTrace,
    SliderCrank,
    crank_harmonics,
    cycle_angles,
    engine_torque,
    wiebe_cycle,
)

CRANK = SliderCrank(
    bore=84e-3, stroke=90e-3, rod_length=150e-3, reciprocating_mass=0.7, compression_ratio=17.5
)
SPEED = 800 * gc.units.rpm
FIRED = dict(
    heat_release=900.0,
    start_of_combustion=-6 * gc.units.deg,
    combustion_duration=50 * gc.units.deg,
    intake_pressure=1.0 * gc.units.bar,
    exhaust_pressure=1.15 * gc.units.bar,
    polytropic_exponent=1.33,
)


def _fired(samples=1440):
    return wiebe_cycle(CRANK, samples=samples, **FIRED)


def test_motored_pressure_is_the_polytrope():
    # Without heat release the closed part is p V^n = p_ivc V_bdc^n exactly (the
    # quadrature then integrates zero); gas exchange at the two constant pressures.
    trace = wiebe_cycle(CRANK, **{**FIRED, "heat_release": 0.0})
    theta = trace.theta
    v = CRANK.volume(theta)
    v_bdc = float(CRANK.volume(math.pi))
    n = FIRED["polytropic_exponent"]
    closed = (theta <= math.pi) | (theta >= 3 * math.pi)
    expected = FIRED["intake_pressure"] * (v_bdc / v[closed]) ** n
    np.testing.assert_allclose(trace.pressure[closed], expected, rtol=1e-12)
    exhaust = (theta > math.pi) & (theta < 2 * math.pi)
    assert np.all(trace.pressure[exhaust] == FIRED["exhaust_pressure"])
    assert trace.source.startswith("parametric: polytropic")


@pytest.mark.parametrize("cylinders", [1, 4])
def test_mean_gas_torque_is_the_indicated_work_over_4_pi(cylinders):
    # First law of the parametric closed cycle (Heywood 1988, eq. 9.25 with gamma -> n):
    # p dV = dQ - d(pV)/(n-1), so W_closed = Q - V_bdc (p_evo - p_ivc)/(n-1), plus the
    # pumping work (p_intake - p_exhaust) V_d. Mean torque per cylinder = W / (4 pi).
    # Tolerance 2e-5 relative: the heat-release quadrature and the torque's rectangle
    # rule are second order in the 0.5° step, ~1e-5 here.
    trace = _fired()
    n = FIRED["polytropic_exponent"]
    v_bdc = float(CRANK.volume(math.pi))
    p_evo = float(trace.at(math.pi))
    w_closed = FIRED["heat_release"] - v_bdc * (p_evo - FIRED["intake_pressure"]) / (n - 1)
    work = w_closed + (FIRED["intake_pressure"] - FIRED["exhaust_pressure"]) * CRANK.displacement
    torque = engine_torque(Engine(CRANK, cylinders), trace, SPEED)
    assert torque.mean_gas == pytest.approx(cylinders * work / (4 * math.pi), rel=2e-5)
    assert torque.mean == pytest.approx(torque.mean_gas, rel=1e-12)  # inertia averages out
    assert trace.indicated_work(CRANK) == pytest.approx(work, rel=2e-5)
    assert work > 0.3 * FIRED["heat_release"]  # a plausible efficiency, not a sign error


def test_the_gas_torque_is_the_piston_force_through_the_lever():
    # Spot check of T_g = (p - p_cc) A ds/dθ at a few angles, against a direct evaluation.
    trace = _fired()
    torque = engine_torque(Engine(CRANK, 1), trace, SPEED, crankcase_pressure=0.9e5)
    for j in (10, 100, 400, 1000):
        th = torque.theta[j]
        direct = (trace.at(th) - 0.9e5) * CRANK.piston_area * CRANK.velocity_ratio(th)
        assert torque.gas[j] == pytest.approx(float(direct), rel=1e-12)


def test_a_pressure_equal_to_the_crankcase_gives_no_gas_torque():
    flat = PressureTrace(cycle_angles(720), np.full(720, 1.3e5))
    torque = engine_torque(Engine(CRANK, 3), flat, SPEED, crankcase_pressure=1.3e5)
    assert np.all(torque.gas == 0.0)
    # A constant pressure against another crankcase pressure still rocks the crank, but
    # averages to zero over the cycle (∮ dV = 0).
    other = engine_torque(Engine(CRANK, 1), flat, SPEED, crankcase_pressure=1.0e5)
    assert np.abs(other.gas).max() > 1.0  # 0.3 bar on the piston: ~8 N m peak
    assert abs(other.mean_gas) < 1e-9 * np.abs(other.gas).max()


def test_the_motored_symmetric_engine_has_a_pure_sine_torque():
    # No heat release and equal intake and exhaust pressures: p(θ) = p(-θ) and s' is
    # odd, so the gas torque is odd about firing TDC: zero mean, every order a sine
    # (phase ±pi/2). The inertia torque is odd too. Bound: rounding, 1e-9 of the peak.
    trace = wiebe_cycle(
        CRANK, **{**FIRED, "heat_release": 0.0, "exhaust_pressure": FIRED["intake_pressure"]}
    )
    torque = engine_torque(Engine(CRANK, 1), trace, SPEED)
    peak = np.abs(torque.total).max()
    h = torque.harmonics()
    assert abs(h.mean) < 1e-9 * peak
    cosine = h.amplitudes * np.cos(h.phases)
    assert np.abs(cosine).max() < 1e-9 * peak
    assert h.amplitude(1.0) > 1e-3 * peak  # not trivially zero


@pytest.mark.parametrize("cylinders", [2, 3, 4, 5, 6, 8])
def test_equal_firing_keeps_only_multiples_of_half_the_cylinders(cylinders):
    # The cylinders' phasors at half order q add to N times one cylinder's when q is a
    # multiple of N/2 and cancel otherwise (sum of N-th roots of unity). Bounds: rounding,
    # 1e-9 of the largest single-cylinder amplitude.
    trace = _fired()
    one = engine_torque(Engine(CRANK, 1), trace, SPEED).harmonics()
    many = engine_torque(Engine(CRANK, cylinders), trace, SPEED).harmonics()
    scale = one.amplitudes.max()
    multiple = np.isclose(np.mod(2 * many.orders, cylinders), 0.0) | np.isclose(
        np.mod(2 * many.orders, cylinders), cylinders
    )
    assert np.abs(many.amplitudes[~multiple]).max() < 1e-9 * scale
    np.testing.assert_allclose(
        many.amplitudes[multiple], cylinders * one.amplitudes[multiple], atol=1e-9 * scale
    )
    kept = many.orders[multiple][:3]
    np.testing.assert_allclose(kept, cylinders / 2 * np.arange(1, 4))


@settings(max_examples=25, deadline=None)
@given(
    cylinders=st.integers(1, 8),
    offset=st.integers(0, 839),
    weights=st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6),
)
def test_any_trace_on_equal_firing_keeps_only_the_multiples(cylinders, offset, weights):
    # For an arbitrary smooth pressure trace (random harmonics around a base pressure)
    # and any rotation of the whole firing pattern, the equal-firing sum holds only the
    # orders that are multiples of N/2, at N times one cylinder's amplitude. 840 samples
    # (divisible by 1..8) keep every firing angle on the trace's grid: no interpolation.
    theta = cycle_angles(840)
    p = 20e5 + sum(w * 10e5 * np.cos((k + 1) * theta / 2 + k) for k, w in enumerate(weights))
    trace = PressureTrace(theta, np.abs(p))
    equal = (np.arange(cylinders) * 840 // cylinders + offset) * 4 * math.pi / 840
    many = engine_torque(Engine(CRANK, cylinders, firing_angles=equal), trace, SPEED, samples=840)
    one = engine_torque(Engine(CRANK, 1), trace, SPEED, samples=840).harmonics()
    h = many.harmonics()
    scale = max(one.amplitudes.max(), 1.0)
    k = np.round(2 * h.orders).astype(int)
    multiple = k % cylinders == 0
    assert np.abs(h.amplitudes[~multiple]).max(initial=0.0) < 1e-9 * scale
    np.testing.assert_allclose(
        h.amplitudes[multiple], cylinders * one.amplitudes[multiple], atol=1e-9 * scale
    )


def test_parseval_between_the_trace_and_its_harmonics():
    torque = engine_torque(Engine(CRANK, 4), _fired(), SPEED)
    h = torque.harmonics()
    assert h.mean_square() == pytest.approx(float(np.mean(torque.total**2)), rel=1e-12)
    # Gas and inertia harmonics add as phasors (the decomposition is linear).
    g, i = torque.harmonics("gas"), torque.harmonics("inertia")
    phasor = lambda x: x.amplitudes * np.exp(1j * x.phases)
    np.testing.assert_allclose(phasor(h), phasor(g) + phasor(i), atol=1e-9 * h.amplitudes.max())


def test_firing_order_places_each_cylinder():
    engine = Engine(CRANK, 4, firing_order=(1, 3, 4, 2))
    deg = np.degrees(engine.firing_angles)
    np.testing.assert_allclose(deg, [0.0, 540.0, 180.0, 360.0])  # cylinders 1, 2, 3, 4
    assert engine.firing_frequency_order == 2.0
    assert engine.displacement == pytest.approx(4 * CRANK.displacement)


def test_per_cylinder_traces_and_given_firing_angles_are_single_cylinders_shifted():
    # Independent path: a one-cylinder engine firing at cylinder i's angle, summed.
    base = _fired()
    weak = PressureTrace(base.theta, 0.8 * base.pressure + 0.2e5, source="weak cylinder")
    angles = np.array([0.0, 270.0]) * gc.units.deg  # a 90° V-twin's uneven firing
    torque = engine_torque(Engine(CRANK, 2, firing_angles=angles), [base, weak], SPEED)
    parts = [
        engine_torque(Engine(CRANK, 1, firing_angles=[a]), p, SPEED)
        for a, p in zip(angles, [base, weak])
    ]
    np.testing.assert_allclose(torque.total, parts[0].total + parts[1].total, rtol=1e-12, atol=1e-9)
    assert torque.sources == (base.source, "weak cylinder")
    # The shift theorem: a cylinder firing at alpha multiplies order q by exp(-i q alpha).
    one = parts[1].harmonics()
    zero = engine_torque(Engine(CRANK, 1), weak, SPEED).harmonics()
    shifted = zero.amplitudes * np.exp(1j * (zero.phases - one.orders * angles[1]))
    np.testing.assert_allclose(
        one.amplitudes * np.exp(1j * one.phases), shifted, atol=1e-9 * zero.amplitudes.max()
    )


def test_inertia_torque_grows_with_the_square_of_speed():
    trace = _fired()
    a = engine_torque(Engine(CRANK, 4), trace, SPEED)
    b = engine_torque(Engine(CRANK, 4), trace, 2 * SPEED)
    np.testing.assert_allclose(b.inertia, 4 * a.inertia, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(a.gas, b.gas)


def test_add_to_drives_the_flywheel_with_the_computed_torque():
    # The model's load, at the simulated crank angle, equals the harmonic series of the
    # trace: J theta'' against the series rebuilt to the same orders.
    torque = engine_torque(Engine(CRANK, 4), _fired(samples=256), SPEED)
    m = gc.Model()
    m.add_inertia("flywheel", 30.0)
    m.set_speed("flywheel", SPEED)
    torque.add_to(m, "engine", "flywheel", max_order=8, mean=0.0)
    record = m.spec("engine")
    assert [r[0] for r in record.orders] == list(np.arange(1, 17) / 2)
    sol = gc.simulate(m, t_end=0.2, dt=1e-3)
    rebuilt = torque.harmonics().evaluate(sol.position("flywheel"), max_order=8) - torque.mean
    np.testing.assert_allclose(30.0 * sol.acceleration("flywheel"), rebuilt, atol=1e-9 * 400)


def test_replace_in_swaps_a_presets_engine_orders_and_keeps_its_mean():
    preset = gc.presets.neutral_rattle(crank_angle=True)
    torque = engine_torque(Engine(CRANK, 2), _fired(), SPEED)
    model = torque.replace_in(preset, max_order=4, min_amplitude=1e-9)
    record, before = model.spec("engine"), preset.spec("engine")
    assert record.mean == before.mean and record.reference == before.reference
    assert list(record.orders) == torque.orders(4, min_amplitude=1e-9)
    assert [r[0] for r in record.orders] == [1.0, 2.0, 3.0, 4.0]  # a twin: whole orders
    assert preset.spec("engine").orders == before.orders  # the preset is not changed
    with pytest.raises(ValueError, match="load 'engine' must be a crank-angle load"):
        torque.replace_in(gc.presets.neutral_rattle())
    with pytest.raises(ValueError, match="load 'motor' is not a load of the model"):
        torque.replace_in(preset, "motor")


def test_plot_torque_returns_the_figure():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = engine_torque(Engine(CRANK, 4), _fired(), SPEED).plot_torque(max_order=6)
    assert len(fig.axes) == 2
    assert fig.axes[0].get_xlabel().startswith("crank angle")
    plt.close(fig)
    fig = _fired().plot(CRANK)
    assert len(fig.axes) == 2 and fig.axes[1].get_xscale() == "log"
    plt.close(fig)
    assert len(_fired().plot().axes) == 1
    plt.close("all")
    with pytest.raises(ValueError, match="crank must be a SliderCrank with a compression_ratio"):
        _fired().plot(SliderCrank(0.08, 0.09, 0.15))


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: Engine(CRANK, 0), "cylinders must be an integer >= 1, got 0"),
        (lambda: Engine("crank", 2), "crank must be a SliderCrank, got str"),
        (
            lambda: Engine(CRANK, 3, firing_order=(1, 2, 2)),
            "firing_order must list the cylinders 1 .. 3",
        ),
        (
            lambda: Engine(CRANK, 2, firing_angles=[0.0]),
            "firing_angles must be 2 finite crank angles",
        ),
        (
            lambda: Engine(CRANK, 2, firing_order=(1, 2), firing_angles=[0.0, 1.0]),
            "give firing_order",
        ),
        (
            lambda: engine_torque(Engine(CRANK, 2), [_fired()], SPEED),
            "pressure must be a PressureTrace or 2",
        ),
        (
            lambda: engine_torque(Engine(CRANK, 2), _fired(), -1.0),
            "speed must be a positive finite number, got -1.0",
        ),
        (
            lambda: engine_torque(Engine(CRANK, 2), _fired(), SPEED, samples=8),
            "samples must be an integer >= 16, got 8",
        ),
        (
            lambda: engine_torque(Engine(CRANK, 2), _fired(), SPEED, crankcase_pressure=-1.0),
            "crankcase_pressure must be finite and >= 0 Pa, got -1.0",
        ),
        (
            lambda: engine_torque(CRANK, _fired(), SPEED),
            "engine must be an Engine, got SliderCrank",
        ),
        (lambda: engine_torque(Engine(CRANK, 2), _fired(), SPEED).harmonics("x"), "part must be"),
        (
            lambda: PressureTrace([0.0, 1.0, 0.5, 2.0], [1.0] * 4),
            "theta must increase, got 1.0 then 0.5",
        ),
        (
            lambda: PressureTrace(np.linspace(0, 13, 5), [1.0] * 5),
            "theta must span less than one cycle",
        ),
        (
            lambda: PressureTrace([0.0, 1.0, 2.0, 3.0], [1.0, -1.0, 1.0, 1.0]),
            "pressure must be absolute",
        ),
        (
            lambda: PressureTrace([0.0, 1.0, 2.0], [1.0] * 3),
            "theta must be 1-D with at least 4 samples",
        ),
        (
            lambda: PressureTrace([0.0, 1.0, 2.0, 3.0], [1.0] * 5),
            "theta and pressure must have the same length",
        ),
        (
            lambda: wiebe_cycle(SliderCrank(0.08, 0.09, 0.15), **FIRED),
            "crank must have a compression_ratio",
        ),
        (
            lambda: wiebe_cycle(CRANK, **{**FIRED, "heat_release": -1.0}),
            "heat_release must be finite and >= 0 J",
        ),
        (
            lambda: wiebe_cycle(CRANK, **{**FIRED, "combustion_duration": 3.5}),
            "must keep the combustion between inlet valve closing",
        ),
        (
            lambda: wiebe_cycle(CRANK, **{**FIRED, "polytropic_exponent": 1.0}),
            "polytropic_exponent must be finite and > 1",
        ),
        (
            lambda: wiebe_cycle(CRANK, wiebe_a=0.0, **FIRED),
            "wiebe_a must be a positive finite number",
        ),
        (lambda: wiebe_cycle(CRANK, wiebe_m=-2.0, **FIRED), "wiebe_m must be finite and > -1"),
    ],
)
def test_bad_input_is_refused_naming_the_argument(call, message):
    with pytest.raises(
        ValueError, match=message.replace("(", r"\(").replace(")", r"\)").replace(".", r"\.")
    ):
        call()


def test_the_namespace():
    assert gc.excitation.engine_torque is engine_torque and "excitation" in gc.__all__
    assert gc.units.bar == 1e5
    assert crank_harmonics is gc.excitation.harmonics.crank_harmonics
