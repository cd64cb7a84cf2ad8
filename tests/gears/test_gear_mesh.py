"""The gear mesh in simulation: static transmission error, the mesh-frequency spectrum,
phase locking under speed variation, defect signatures, per-pair separation, a
solve_ivp cross-check, the executable repr and bad input."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import gearcore as gc
from gearcore import gears

deg = math.pi / 180
PAIR = gears.GearPair(gears.Gear(20, 3e-3, 20 * deg, 0.02), gears.Gear(31, 3e-3, 20 * deg, 0.02))
RB1, RB2 = PAIR.base_radii
P = PAIR.mesh_period
J_P, J_G = 2e-4, 7e-4


def constant_stiffness(k):
    return gears.mesh_table([0.0, P / 3, 2 * P / 3], [k, k, k], P)


def driven_gear_model(
    omega,
    *,
    torque=20.0,
    damping=500.0,
    defects=(),
    pinion_errors=None,
    law="elastobacklash",
    stiffness=None,
    backlash=1e-4,
    **mesh,
):
    """Pinion prescribed at constant speed; the gear free, loaded by a viscous drag that
    takes `torque` (pinion side) at the nominal speed."""
    m = gc.Model()
    m.add_inertia("pinion", J_P)
    m.add_inertia("gear", J_G)
    w_g = omega * RB1 / RB2
    m.prescribe("pinion", speed=omega)
    m.set_speed("gear", w_g)
    m.add_drag("load", "gear", viscous=torque * RB2 / RB1 / w_g)
    m.add_gear_mesh(
        "mesh",
        "pinion",
        "gear",
        pair=PAIR,
        stiffness=stiffness,
        backlash=backlash,
        damping=damping,
        defects=defects,
        pinion_errors=pinion_errors,
        law=law,
        **mesh,
    )
    return m


@pytest.mark.parametrize("offset, level", [(0.0, "double"), (0.25, "single")])
def test_static_transmission_error_is_T_over_rb_k(offset, level):
    T, b = 20.0, 1e-4
    wave = PAIR.rectangular_wave()
    for stiffness in (constant_stiffness(3e8), wave):
        m = gc.Model()
        m.add_inertia("pinion", J_P)
        m.add_inertia("gear", J_G)
        m.prescribe("gear")  # held
        m.add_load("T", "pinion", mean=T)
        m.add_gear_mesh(
            "mesh",
            "pinion",
            "gear",
            pair=PAIR,
            stiffness=stiffness,
            backlash=b,
            damping=3000.0,
            phase_offset=offset,
        )
        sol = gc.simulate(m, t_end=0.02, dt=1e-4, rtol=1e-10)
        theta = sol.position("pinion")[-1]
        phi = theta + offset
        k = float(stiffness.mesh(phi))
        if stiffness is wave:  # the phase lies where intended
            d = PAIR.contact_ratio - 1
            assert (phi % P < d * P) == (level == "double")
        # delta = r_b1 theta = b/2 + T/(r_b1 k): the static transmission error.
        assert RB1 * theta - 0.5 * b == pytest.approx(T / (RB1 * k), rel=1e-7)
        assert sol.force("mesh")[-1] == pytest.approx(T / RB1, rel=1e-7)


def harmonic_spectrum(x, dt, f_p, z=20):
    """One-sided amplitude spectrum over a whole number of revolutions, the mesh
    harmonics' mask (orders that are multiples of z) and the shaft orders."""
    amp = np.abs(np.fft.rfft(x - x.mean())) / x.size
    order = np.rint(np.fft.rfftfreq(x.size, dt) / f_p).astype(int)
    return amp, order, (order % z == 0) & (order > 0)


def test_mesh_force_spectrum_peaks_at_the_mesh_frequency():
    f_p, dt = 25.0, 1.0 / 20000  # pinion rev/s: mesh frequency 500 Hz, 40 samples each
    # A smooth mesh stiffness (±20 % at the mesh frequency): the force follows it. The
    # phase offset keeps the samples off the rectangular wave's jumps (a sample exactly
    # on a jump may read either side).
    phases = np.arange(16) * P / 16
    smooth = gears.mesh_table(phases, 3e8 * (1 + 0.2 * np.cos(2 * np.pi * phases / P)), P)
    m = driven_gear_model(2 * math.pi * f_p, stiffness=smooth, phase_offset=0.01)
    sol = gc.simulate(m, t_end=0.2, dt=dt)
    window = sol.window((0.08, 0.2 - dt))  # 3 revolutions exactly (2400 samples)
    f = sol.force("mesh")[window]
    assert f.size == 2400
    amp, order, mesh = harmonic_spectrum(f, dt, f_p)
    assert order[np.argmax(amp)] == 20
    assert amp[~mesh][1:].max() < 1e-5 * amp.max()  # nothing between the mesh harmonics
    assert f.mean() == pytest.approx(20.0 / RB1, rel=1e-3)
    # The rectangular wave: its transmission error peaks at the mesh frequency too. (Its
    # force is dominated by the harmonics near the 5 kHz mesh mode, ten times higher.)
    m = driven_gear_model(2 * math.pi * f_p, phase_offset=0.01)
    sol = gc.simulate(m, t_end=0.2, dt=dt)
    dte = (RB1 * sol.position("pinion") - RB2 * sol.position("gear"))[window]
    amp, order, mesh = harmonic_spectrum(dte, dt, f_p)
    assert order[np.argmax(amp)] == 20
    assert amp[~mesh][1:].max() < 1e-6 * amp.max()
    assert np.all(sol.contact("mesh")[window] == 1)


def test_defect_adds_shaft_order_components_and_sidebands():
    f_p, dt = 25.0, 1.0 / 20000
    spectra = {}
    for label, defects in (("healthy", ()), ("spall", [gears.ToothDefect("pinion", 3, 0.008)])):
        m = driven_gear_model(2 * math.pi * f_p, defects=defects, phase_offset=0.01)
        sol = gc.simulate(m, t_end=0.2, dt=dt)
        a = sol.acceleration("gear")[sol.window((0.08, 0.2 - dt))]
        spectra[label], order, mesh = harmonic_spectrum(a, dt, f_p)
    healthy, spall = spectra["healthy"], spectra["spall"]
    mesh_line = healthy[order == 20][0]
    assert healthy[~mesh][1:].max() < 1e-6 * healthy.max()  # mesh harmonics only
    for n in (1, 2, 19, 21):  # shaft orders and the mesh line's first sidebands
        assert spall[order == n][0] > 1e-2 * mesh_line


def test_phase_stays_locked_to_the_teeth_when_speed_varies():
    """Free pinion and gear; a torque fluctuation swings the pinion by ±0.1 rad (a third
    of a mesh period) around its nominal angle. The force is k_m(φ)·(δ − b/2) + c
    k_m(φ)/k_mean·δ' with φ the simulated pinion angle at every sample."""
    b, c, omega, T = 1e-4, 400.0, 100.0, 20.0
    wave = PAIR.rectangular_wave()
    m = gc.Model()
    m.add_inertia("pinion", J_P)
    m.add_inertia("gear", J_G)
    w_g = omega * RB1 / RB2
    m.set_speed("pinion", omega)
    m.set_speed("gear", w_g)
    m.set_initial("pinion", position=0.5 * b / RB1 + T / (RB1**2 * wave.mean))
    # A torque fluctuation at 30 Hz that swings the pair by ±0.1 rad against its inertia
    # and the load's viscous drag (both seen at the pinion).
    j_eff = J_P + J_G * (RB1 / RB2) ** 2
    visc = T * RB2 / RB1 / w_g
    big = 2 * math.pi * 30
    amp = 0.1 * big * abs(visc * (RB1 / RB2) ** 2 + 1j * j_eff * big)
    m.add_load("T", "pinion", mean=T, harmonics=[(big, amp, 0.0)])
    m.add_drag("load", "gear", viscous=visc)
    m.add_gear_mesh("mesh", "pinion", "gear", pair=PAIR, backlash=b, damping=c, law="kelvin_voigt")
    sol = gc.simulate(m, t_end=0.1, dt=2e-5)
    theta = sol.position("pinion")
    swing = theta - omega * sol.t
    assert swing.max() - swing.min() > 0.15  # about half a mesh period peak to peak
    delta = RB1 * theta - RB2 * sol.position("gear")
    rate = RB1 * sol.velocity("pinion") - RB2 * sol.velocity("gear")
    contact = sol.contact("mesh") == 1
    assert contact.mean() > 0.9  # a few start-up impacts, then steady contact
    assert np.all(sol.force("mesh")[~contact] == 0.0)
    k = wave.mesh(theta)
    expected = np.maximum(k * (delta - 0.5 * b) + c * k / wave.mean * rate, 0.0)
    # Away from the jumps by more than a picoradian (where the side is rounding).
    frac = np.mod(theta, P) / P
    d = PAIR.contact_ratio - 1
    clear = contact & (np.minimum.reduce([np.abs(frac - d), frac, 1 - frac]) > 1e-11)
    assert np.allclose(sol.force("mesh")[clear], expected[clear], rtol=1e-9, atol=1e-9 * T / RB1)
    # The nominal angle would have put a quarter of the samples on the wrong level.
    wrong = wave.mesh(omega * sol.t) != k
    assert wrong.mean() > 0.2


def test_per_pair_separation_under_light_load():
    """Pinion tooth 3 is thin by 20 µm, four times the single pair's static deflection:
    under this light load its pair never shares the load; while it is alone the mesh
    loses contact once per pass until the gear closes the 20 µm."""
    omega, b, e3 = 10.0, 1e-4, 20e-6
    wave = PAIR.rectangular_wave()
    k_s = wave.maximum
    F = 5e-6 * k_s  # N: 5 µm on one pair
    errors = [0.0] * 20
    errors[3] = e3
    m = gc.Model()
    m.add_inertia("pinion", J_P)
    m.add_inertia("gear", J_G)
    m.prescribe("pinion", speed=omega)
    m.set_speed("gear", omega * RB1 / RB2)
    m.set_initial("gear", position=-(0.5 * b + 2.5e-6) / RB2)
    m.add_load("brake", "gear", mean=-F * RB2)
    m.add_gear_mesh(
        "mesh", "pinion", "gear", pair=PAIR, backlash=b, damping=2e4, pinion_errors=errors
    )
    t_end = round(5.5 * P / omega, 4)
    sol = gc.simulate(m, t_end=t_end, dt=1e-4)
    delta = RB1 * sol.position("pinion") - RB2 * sol.position("gear")
    phi = sol.position("pinion")
    d = PAIR.contact_ratio - 1
    n_new = np.floor(phi / P).astype(int)  # the newest pair in contact
    frac = phi / P - n_new
    double = frac < d
    # Quasi-static: the loaded pairs share F.
    expected = np.where(double, F / (2 * k_s), F / k_s)
    with_3 = (n_new == 3) | ((n_new == 4) & double)  # pair 3 in the zone
    alone_3 = (n_new == 3) & ~double
    expected = np.where(with_3 & double, F / k_s, expected)  # pair 2 or 4 carries it alone
    expected = np.where(alone_3, e3 + F / k_s, expected)
    # Mid-zone samples (a tenth of the zone clear of its ends).
    zone_pos = np.where(double, frac / d, (frac - d) / (1 - d))
    mid = (zone_pos > 0.1) & (zone_pos < 0.9) & (phi > 0.3 * P)
    assert mid.sum() > 100
    assert np.allclose(delta[mid] - 0.5 * b, expected[mid], rtol=1e-3, atol=2e-9)
    # Contact loss when pair 3 takes over alone, regained after 20 µm of free fall.
    ev = sol.events
    seps = ev[ev.kind == "separation"].time.to_numpy()
    hits = ev[ev.kind == "impact"].time.to_numpy()
    assert len(seps) >= 1 and len(hits) >= 1
    assert (omega * seps[0]) / P == pytest.approx(3 + d, abs=1e-6)  # pair 2 leaves
    assert np.all(sol.contact("mesh")[mid] == 1)


def test_matches_solve_ivp_on_a_two_dof_gear_pair_with_backlash():
    """Pinion and gear inertias, a rectangular-wave mesh with backlash (ElastoBacklash),
    torque with a fluctuation, a viscous load: the pinion starts inside the backlash and
    impacts. The scipy side is an independent event-driven integration in absolute
    coordinates, its mode held between events as the engine does."""
    b, c, omega, T, A = 1e-4, 600.0, 100.0, 20.0, 8.0
    wave = PAIR.rectangular_wave()
    k_mean, d = wave.mean, PAIR.contact_ratio - 1
    k_s = wave.maximum
    w_g = omega * RB1 / RB2
    visc = T * RB2 / RB1 / w_g
    t_end = 0.02

    m = gc.Model()
    m.add_inertia("pinion", J_P)
    m.add_inertia("gear", J_G)
    m.set_speed("pinion", omega)
    m.set_speed("gear", w_g)
    m.add_load("T", "pinion", mean=T, harmonics=[(900.0, A, 0.3)])
    m.add_drag("load", "gear", viscous=visc)
    m.add_gear_mesh("mesh", "pinion", "gear", pair=PAIR, backlash=b, damping=c)
    sol = gc.simulate(m, t_end=t_end, dt=1e-5, rtol=1e-11)
    assert (sol.events.kind == "impact").sum() >= 2  # it rattles before settling

    def mesh_force(y, k, side):
        delta = RB1 * y[0] - RB2 * y[1]
        rate = RB1 * y[2] - RB2 * y[3]
        cc = c / k_mean
        if side == 0:
            return 0.0
        pen = side * (delta - side * 0.5 * b)
        r = side * rate
        fc, fd = pen, cc * r
        f = fc + min(fc, fd)
        if fd >= fc:
            f = 2 * fc if fc > 0 else 0.0
        elif fc + fd <= 0:
            f = 0.0
        return side * k * f

    def rhs(t, y, k, side):
        f = mesh_force(y, k, side)
        tq = T + A * math.cos(900.0 * t + 0.3)
        return [y[2], y[3], (tq - RB1 * f) / J_P, (RB2 * f - visc * y[3]) / J_G]

    def boundary(j):  # start of phase interval j: double contact for even j
        return (j // 2) * P + (j % 2) * d * P

    def delta_of(y_):
        return RB1 * y_[0] - RB2 * y_[1]

    t, y = 0.0, np.array([0.0, 0.0, omega, w_g])
    j = 2 * math.floor(y[0] / P) + (0 if (y[0] / P) % 1 < d else 1)
    side = 0  # starts inside the backlash
    ts, ws = [], []
    while t < t_end:
        k = 2 * k_s if j % 2 == 0 else k_s
        x_next = boundary(j + 1)

        def phase_event(t_, y_, *a):
            return y_[0] - x_next

        def drive_surface(t_, y_, *a):
            return delta_of(y_) - 0.5 * b if side >= 0 else 1.0

        def coast_surface(t_, y_, *a):
            return delta_of(y_) + 0.5 * b if side <= 0 else 1.0

        phase_event.direction = 1
        drive_surface.direction = 1 if side == 0 else -1
        coast_surface.direction = -1 if side == 0 else 1
        for ev in (phase_event, drive_surface, coast_surface):
            ev.terminal = True
        # The step cap keeps a free flight from stepping over a short excursion
        # through a surface (both ends on one side: no sign change to detect).
        res = solve_ivp(
            rhs,
            (t, t_end),
            y,
            method="DOP853",
            rtol=1e-12,
            atol=1e-15,
            args=(k, side),
            events=(phase_event, drive_surface, coast_surface),
            dense_output=True,
            max_step=5e-6,
        )
        grid = sol.t[(sol.t >= t) & (sol.t <= res.t[-1])]
        ts.append(grid)
        ws.append(res.sol(grid)[3])
        t, y = res.t[-1], res.y[:, -1]
        if res.status != 1:
            break
        fired = [len(e) > 0 for e in res.t_events]
        if fired[0]:
            j += 1
        if fired[1]:
            side = 1 if side == 0 else 0
        if fired[2]:
            side = -1 if side == 0 else 0
    t_ref = np.concatenate(ts)
    w_ref = np.concatenate(ws)
    idx = np.searchsorted(sol.t, t_ref)
    w = sol.velocity("gear")[idx]
    spread = w_ref.max() - w_ref.min()
    assert spread > 1.0
    assert np.max(np.abs(w - w_ref)) < 1e-7 * spread  # measured 1.6e-8


def test_executable_repr_and_replay():
    m = driven_gear_model(
        50.0,
        defects=[gears.ToothDefect("pinion", 3, 0.004, depth=1e-6)],
        pinion_errors=[1e-6] * 20,
        phase_offset=0.1,
        jump_threshold=0.1,
    )
    text = repr(m)
    assert "m.add_gear_mesh('mesh', 'pinion', 'gear', pair=gearcore.gears.GearPair(" in text
    scope = {"gearcore": gc}
    exec(text, scope)
    assert repr(scope["m"]) == text
    sol = gc.simulate(m, t_end=0.01, dt=1e-4)
    assert repr(sol.model) == text
    again = gc.simulate(scope["m"], t_end=0.01, dt=1e-4)
    assert np.array_equal(again.force("mesh"), sol.force("mesh"))
    info = m.gear_mesh_info("mesh")
    assert info["slots"] == 3 and len(info["phase_points"]) == 2
    # Pair 3 alone in single contact, its pinion tooth 20 % spalled.
    assert m.gear_mesh_stiffness("mesh", [3.7 * P])[0] == pytest.approx(
        0.8 * PAIR.rectangular_wave().maximum
    )


def test_sliced_helical_mesh_runs_without_phase_events():
    beta = 20 * deg
    hp = gears.GearPair(
        gears.Gear(20, 3e-3, 20 * deg, 0.02, helix_angle=beta),
        gears.Gear(31, 3e-3, 20 * deg, 0.02, helix_angle=beta),
    )
    k = hp.sliced_stiffness(30)
    runs = {}
    for thr in (0.05, 0.0):
        m = gc.Model()
        m.add_inertia("pinion", J_P)
        m.add_inertia("gear", J_G)
        r1, r2 = hp.base_radii
        m.prescribe("pinion", speed=100.0)
        m.set_speed("gear", 100.0 * r1 / r2)
        m.add_drag("load", "gear", viscous=20.0 * r2 / r1 / (100.0 * r1 / r2))
        m.add_gear_mesh(
            "mesh",
            "pinion",
            "gear",
            pair=hp,
            stiffness=k,
            backlash=1e-4,
            damping=800.0,
            jump_threshold=thr,
        )
        runs[thr] = gc.simulate(m, t_end=0.03, dt=1e-4)
        info = m.gear_mesh_info("mesh")
        assert (len(info["phase_points"]) == 0) == (thr > 0)
    bridged, evented = runs[0.05], runs[0.0]
    # Bridged: re-initialized only at the start-up impacts (contact events).
    assert bridged.stats["reinitializations"] == bridged.stats["events"]
    # Evented: at every slice's entry and exit, 60 per mesh period.
    periods = 100.0 * 0.03 / P
    assert evented.stats["reinitializations"] > 50 * periods
    f_b = bridged.force("mesh")[100:]
    assert f_b.mean() == pytest.approx(20.0 / hp.base_radii[0], rel=2e-3)
    # The bridges (2 % of the period each) smooth the staircase into ramps, a small
    # change of the stiffness: the forces agree within a few per cent.
    assert np.max(np.abs(f_b - evented.force("mesh")[100:])) < 0.03 * f_b.mean()


def test_bad_gear_mesh_input_names_the_argument():
    def model():
        m = gc.Model()
        m.add_inertia("pinion", J_P)
        m.add_inertia("gear", J_G)
        m.add_mass("y", 1.0)
        return m

    cases = [
        (
            dict(pair=PAIR, defects=[gears.ToothDefect("pinion", 20, 0.002)]),
            r"tooth must lie in \[0, 19\]",
        ),
        (
            dict(pair=PAIR, defects=[gears.ToothDefect("gear", 31, 0.002)]),
            r"tooth must lie in \[0, 30\]",
        ),
        (
            dict(pair=PAIR, defects=[gears.ToothDefect("pinion", 2, 0.03)]),
            "must not exceed the face width",
        ),
        (
            dict(pair=PAIR, defects=[gears.ToothDefect("pinion", 2, 0.0195)]),
            "at least 5 % must remain",
        ),
        (
            dict(pair=PAIR, stiffness=gears.rectangular_wave(1.6, 2 * math.pi / 21, mean=1e8)),
            "period",
        ),
        (dict(stiffness=PAIR.rectangular_wave()), "without pair"),
        (dict(pair=PAIR, pinion_errors=[0.0] * 19), r"one value per tooth \(20\)"),
        (dict(pair=PAIR, lateral=("gear", None)), "must be translational"),
        (dict(pair=PAIR, law="coulomb"), "law must be"),
        (dict(pair=PAIR, backlash=-1.0), "backlash"),
        (dict(pair="PAIR"), "pair must be a gearcore.gears.GearPair"),
        (
            dict(base_radii=(0.03, 0.04), teeth=(20.5, 31), stiffness=PAIR.rectangular_wave()),
            r"teeth\[0\] must be an integer",
        ),
    ]
    for kw, message in cases:
        m = model()
        with pytest.raises(ValueError, match=message):
            m.add_gear_mesh("mesh", "pinion", "gear", **kw)
        assert m.elements == []  # nothing recorded or added
    m = model()
    with pytest.raises(ValueError, match="must be a rotational DOF"):
        m.add_gear_mesh("mesh", "pinion", "y", pair=PAIR)
    rack = gears.GearPair(gears.Gear(20, 3e-3, 20 * deg, 0.02), gears.Rack(3e-3, 20 * deg, 0.02))
    with pytest.raises(ValueError, match="rack"):
        m.add_gear_mesh("mesh", "pinion", "gear", pair=rack)


def test_gear_pair_6dof_preset():
    m = gc.presets.gear_pair_6dof()
    assert m.dofs == ["motor", "pinion", "gear", "load", "pinion_y", "gear_y"]
    assert m.element_kind("mesh") == "gear_mesh"
    omega = gc.natural_frequencies(m)
    assert omega.size == 6 and omega[0] < 1e-3 * omega[1]  # the drive's rigid-body mode
    sol = gc.simulate(m, t_end=0.1, dt=5e-5, rtol=1e-7)
    # It starts in static equilibrium: the mesh never opens, the speeds hold.
    assert np.all(sol.contact("mesh") == 1)
    w = gc.presets.GEAR_PAIR_6DOF["speed"]
    late = sol.t >= 0.05
    assert sol.velocity("motor")[late].mean() == pytest.approx(w, rel=1e-5)
    assert sol.force("shaft_2")[late].mean() == pytest.approx(20.0, rel=1e-4)
    dte = gc.presets.mesh_deflection(sol)
    rb2 = m.parameters("mesh")["pair"].base_radii[1]
    # The mean static transmission error is F·mean(1/k) over the mesh period.
    phi = np.linspace(0.0, P, 4000, endpoint=False)
    compliance = np.mean(1.0 / m.gear_mesh_stiffness("mesh", phi))
    assert dte[late].mean() - 30e-6 == pytest.approx(20.0 / rb2 * compliance, rel=0.05)
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) \['sped'\]"):
        gc.presets.gear_pair_6dof(sped=100.0)


def test_kurtosis_and_crest_factor_rise_with_the_defect():
    """The seed's conclusion on its own model class (the full study is a later issue)."""
    out = []
    for fraction in (0.0, 0.2, 0.4):
        m = gc.presets.gear_pair_6dof(
            defects=gc.presets.gear_pair.defect(fraction * 0.023, tooth=3)
        )
        sol = gc.simulate(m, t_end=0.12, dt=5e-5, rtol=1e-7)
        a = sol.acceleration("gear_y")[sol.window((0.04, 0.12))]
        out.append((gc.signal.kurtosis(a), gc.signal.crest_factor(a)))
    kurt, crest = zip(*out)
    assert kurt[0] < kurt[1] < kurt[2]
    assert crest[0] < crest[1] < crest[2]


def test_event_logic_converges_as_the_tolerance_tightens():
    """Impacts in the backlash and pair entries/exits, at several tolerances against a
    tight run: the same events, errors falling with rtol."""
    m = gc.Model()
    m.add_inertia("pinion", J_P)
    m.add_inertia("gear", J_G)
    w_g = 100.0 * RB1 / RB2
    m.set_speed("pinion", 100.0)
    m.set_speed("gear", w_g)
    m.add_load("T", "pinion", mean=20.0, harmonics=[(900.0, 8.0, 0.3)])
    m.add_drag("load", "gear", viscous=20.0 * RB2 / RB1 / w_g)
    m.add_gear_mesh("mesh", "pinion", "gear", pair=PAIR, backlash=1e-4, damping=600.0)
    ref = gc.simulate(m, t_end=0.02, dt=1e-5, rtol=1e-12)
    n_ref = len(ref.events)
    assert n_ref >= 10
    errors = []
    for rtol in (1e-6, 1e-8, 1e-10):
        sol = gc.simulate(m, t_end=0.02, dt=1e-5, rtol=rtol)
        assert len(sol.events) == n_ref
        assert np.allclose(sol.events.time, ref.events.time, atol=1e-6 if rtol > 1e-7 else 1e-8)
        assert sol.stats["reinitializations"] == pytest.approx(
            ref.stats["reinitializations"], abs=2
        )
        errors.append(np.max(np.abs(sol.velocity("gear") - ref.velocity("gear"))))
    assert errors[0] > 10 * errors[1] > 100 * errors[2]  # measured 4e-3, 1.4e-4, 3e-6
    assert errors[2] < 1e-5  # rad/s, of a speed range of about 20


def test_extra_terms_enter_delta_and_are_checked():
    # A translational DOF with coefficient c in δ: holding it at y shifts the static
    # transmission error by −c y (δ = r_b1 θ_p − r_b2 θ_g + c y), the force unchanged.
    T, b, k, c, y = 20.0, 1e-4, 3e8, 0.6, 2e-6
    forces = []
    for with_term in (False, True):
        m = gc.Model()
        m.add_inertia("pinion", J_P)
        m.add_inertia("gear", J_G)
        m.add_mass("slider", 1.0)
        m.prescribe("gear")
        m.prescribe("slider", position=y if with_term else 0.0)
        m.add_load("T", "pinion", mean=T)
        m.add_gear_mesh(
            "mesh",
            "pinion",
            "gear",
            pair=PAIR,
            stiffness=constant_stiffness(k),
            backlash=b,
            damping=50.0,
            extra_terms=[("slider", c)],
        )
        theta = (0.5 * b + T / RB1 / k - (c * y if with_term else 0.0)) / RB1
        m.set_initial("pinion", position=theta)
        sol = gc.simulate(m, t_end=0.01, dt=1e-4)
        forces.append(sol.force("mesh"))
    # Both start in static equilibrium: the force is T/r_b1 throughout (1e-6: rtol).
    for f in forces:
        np.testing.assert_allclose(f, T / RB1, rtol=1e-6)
    m = gc.Model()
    m.add_inertia("pinion", J_P)
    m.add_inertia("gear", J_G)
    m.add_mass("slider", 1.0)
    with pytest.raises(ValueError, match="translational"):
        m.add_gear_mesh("mesh", "pinion", "gear", pair=PAIR, extra_terms=[("gear", 1.0)])
    with pytest.raises(ValueError, match="already one of the mesh's DOFs"):
        m.add_gear_mesh(
            "mesh", "pinion", "gear", pair=PAIR, extra_terms=[("slider", 1.0), ("slider", 2.0)]
        )
    with pytest.raises(ValueError, match="coefficient"):
        m.add_gear_mesh("mesh", "pinion", "gear", pair=PAIR, extra_terms=[("slider", "x")])
