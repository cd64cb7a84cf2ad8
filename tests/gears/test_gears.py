"""gearcore.gears: geometry and ISO 6336-1 stiffness against hand calculation, the
rectangular wave's mean and Fourier coefficients, tables, slicing, validation."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import brentq

import gearcore as gc
from gearcore import gears

deg = math.pi / 180


def spur_pair(z1=20, z2=31, m=3e-3, b=0.02, x1=0.0, x2=0.0, **kw):
    return gears.GearPair(
        gears.Gear(z1, m, 20 * deg, b, profile_shift=x1),
        gears.Gear(z2, m, 20 * deg, b, profile_shift=x2),
        **kw,
    )


def test_spur_geometry_by_hand():
    pair = spur_pair()
    # r = z m / 2; r_b = r cos 20°; r_a = r + m; a = (z1 + z2) m / 2.
    r1, r2 = 0.030, 0.0465
    rb1, rb2 = r1 * math.cos(20 * deg), r2 * math.cos(20 * deg)
    assert pair.pinion.pitch_radius == pytest.approx(r1, rel=1e-15)
    assert pair.base_radii == pytest.approx((rb1, rb2), rel=1e-15)
    assert pair.pinion.tip_radius == pytest.approx(0.033, rel=1e-15)
    assert pair.gear.root_radius == pytest.approx(0.0465 - 1.25 * 3e-3, rel=1e-15)
    assert pair.centre_distance == pytest.approx(0.0765, rel=1e-14)
    assert pair.working_pressure_angle == pytest.approx(20 * deg, rel=1e-13)
    # eps_alpha = (sqrt(ra1² − rb1²) + sqrt(ra2² − rb2²) − a sin α) / (π m cos α)
    g = math.sqrt(0.033**2 - rb1**2) + math.sqrt(0.0495**2 - rb2**2) - 0.0765 * math.sin(20 * deg)
    assert pair.line_of_action_length == pytest.approx(g, rel=1e-13)
    assert pair.contact_ratio == pytest.approx(g / (math.pi * 3e-3 * math.cos(20 * deg)), rel=1e-13)
    assert pair.contact_ratio == pytest.approx(1.6088, abs=1e-4)
    assert pair.overlap_ratio == 0.0
    assert pair.mesh_period == pytest.approx(2 * math.pi / 20)
    assert pair.ratio == pytest.approx(31 / 20)
    assert pair.backlash == 0.0


def test_involute_and_its_inverse():
    for a in (1e-3, 0.2, 20 * deg, 0.9, 1.4):
        assert gears.inverse_involute(gears.involute(a)) == pytest.approx(a, rel=1e-13)
    v = 0.0234
    assert gears.inverse_involute(v) == pytest.approx(
        brentq(lambda a: math.tan(a) - a - v, 1e-6, 1.5), rel=1e-13
    )


def test_profile_shifted_pair_working_angle_and_centre_distance():
    z1, z2, x1, x2, m = 14, 30, 0.45, 0.1, 4e-3
    pair = spur_pair(z1, z2, m, 0.03, x1, x2)
    # inv α_w = inv α + 2 tan α (x1 + x2)/(z1 + z2); a_w = a cos α / cos α_w.
    inv_w = math.tan(20 * deg) - 20 * deg + 2 * math.tan(20 * deg) * (x1 + x2) / (z1 + z2)
    alpha_w = brentq(lambda a: math.tan(a) - a - inv_w, 0.1, 1.0, xtol=1e-15)
    a = (z1 + z2) * m / 2
    a_w = a * math.cos(20 * deg) / math.cos(alpha_w)
    assert pair.working_pressure_angle == pytest.approx(alpha_w, rel=1e-12)
    assert pair.centre_distance == pytest.approx(a_w, rel=1e-12)
    # Tip radii grow by x m; the contact ratio by the same formula at a_w, α_w.
    ra1, ra2 = (z1 / 2 + 1 + x1) * m, (z2 / 2 + 1 + x2) * m
    rb1, rb2 = z1 * m / 2 * math.cos(20 * deg), z2 * m / 2 * math.cos(20 * deg)
    g = math.sqrt(ra1**2 - rb1**2) + math.sqrt(ra2**2 - rb2**2) - a_w * math.sin(alpha_w)
    assert pair.contact_ratio == pytest.approx(g / (math.pi * m * math.cos(20 * deg)), rel=1e-12)


def test_backlash_from_a_larger_centre_distance():
    base = spur_pair()
    da = 2e-5
    pair = spur_pair(centre_distance=base.centre_distance + da)
    # First order: j along the line of action = 2 Δa sin α_w.
    assert pair.backlash == pytest.approx(2 * da * math.sin(20 * deg), rel=2e-3)
    with pytest.raises(ValueError, match="zero-backlash distance"):
        spur_pair(centre_distance=base.centre_distance - 1e-5)


def test_helical_geometry_and_overlap_ratio():
    beta = 15 * deg
    p = gears.Gear(23, 2e-3, 20 * deg, 0.025, helix_angle=beta)
    g = gears.Gear(41, 2e-3, 20 * deg, 0.025, helix_angle=-beta)  # opposite hand
    pair = gears.GearPair(p, g)
    alpha_t = math.atan(math.tan(20 * deg) / math.cos(beta))
    assert p.transverse_pressure_angle == pytest.approx(alpha_t)
    assert p.pitch_radius == pytest.approx(23 * 2e-3 / math.cos(beta) / 2)
    assert pair.overlap_ratio == pytest.approx(0.025 * math.sin(beta) / (math.pi * 2e-3))
    beta_b = math.asin(math.sin(beta) * math.cos(20 * deg))
    assert p.virtual_teeth == pytest.approx(23 / (math.cos(beta_b) ** 2 * math.cos(beta)))
    assert pair.total_contact_ratio == pytest.approx(pair.contact_ratio + pair.overlap_ratio)


def test_rack_pair_geometry_by_hand():
    # The safety gear of the rack seed (seeds/002): module 8, 15 teeth, x = 0.2951.
    m, z, x = 8e-3, 15, 0.2951
    pinion = gears.Gear(z, m, 20 * deg, 0.05, profile_shift=x)
    pair = gears.GearPair(pinion, gears.Rack(m, 20 * deg, 0.05))
    rb, ra = z * m / 2 * math.cos(20 * deg), (z / 2 + 1 + x) * m
    g = math.sqrt(ra**2 - rb**2) - rb * math.tan(20 * deg) + (1.0 - x) * m / math.sin(20 * deg)
    assert pair.contact_ratio == pytest.approx(g / (math.pi * m * math.cos(20 * deg)), rel=1e-13)
    assert pair.gear.pitch == pytest.approx(math.pi * m)  # 25.1327 mm, the seed's rack pitch
    assert pair.gear.pitch == pytest.approx(25.1327e-3, abs=1e-7)
    assert pair.centre_distance is None and math.isinf(pair.ratio)


def test_iso_single_and_mesh_stiffness_by_hand():
    pair = spur_pair()
    # ISO 6336-1:2006 Eq. 73, x = 0: q' = C1 + C2/z_n1 + C3/z_n2 (mm µm/N).
    q = 0.04723 + 0.15551 / 20 + 0.25791 / 31
    assert pair.theoretical_single_stiffness() == pytest.approx(1e9 / q, rel=1e-14)
    # c' = c'_th C_M C_R C_B cos β with C_M 0.8, C_R 1, C_B 0.975 (h_fP = 1.25 m).
    assert pair.basic_rack_factor() == pytest.approx(0.975, rel=1e-15)
    c1 = 1e9 / q * 0.8 * 0.975
    assert pair.single_stiffness() == pytest.approx(c1, rel=1e-14)
    assert pair.single_stiffness() / gears.ISO_STIFFNESS_UNIT == pytest.approx(12.3174, abs=1e-4)
    c_ga = c1 * (0.75 * pair.contact_ratio + 0.25)
    assert pair.mesh_stiffness_iso() == pytest.approx(c_ga, rel=1e-14)
    assert pair.mean_mesh_stiffness() == pytest.approx(c_ga * 0.02, rel=1e-14)
    assert pair.pair_stiffness() == pytest.approx(c1 * 0.02, rel=1e-14)


def test_iso_stiffness_with_profile_shift_helix_and_rack():
    x1, x2, beta = 0.3, -0.1, 12 * deg
    p = gears.Gear(19, 2.5e-3, 20 * deg, 0.02, helix_angle=beta, profile_shift=x1)
    g = gears.Gear(47, 2.5e-3, 20 * deg, 0.02, helix_angle=beta, profile_shift=x2)
    pair = gears.GearPair(p, g)
    zn1, zn2 = p.virtual_teeth, g.virtual_teeth
    q = (
        0.04723
        + 0.15551 / zn1
        + 0.25791 / zn2
        - 0.00635 * x1
        - 0.11654 * x1 / zn1
        - 0.00193 * x2
        - 0.24188 * x2 / zn2
        + 0.00529 * x1**2
        + 0.00182 * x2**2
    )
    assert pair.theoretical_single_stiffness() == pytest.approx(1e9 / q, rel=1e-14)
    assert pair.single_stiffness() == pytest.approx(
        1e9 / q * 0.8 * 0.975 * math.cos(beta), rel=1e-14
    )
    # A rack: 1/z_n2 = 0 and x2 = 0.
    rp = gears.GearPair(
        gears.Gear(15, 8e-3, 20 * deg, 0.05, profile_shift=0.2951), gears.Rack(8e-3, 20 * deg, 0.05)
    )
    qr = 0.04723 + 0.15551 / 15 - 0.00635 * 0.2951 - 0.11654 * 0.2951 / 15 + 0.00529 * 0.2951**2
    assert rp.theoretical_single_stiffness() == pytest.approx(1e9 / qr, rel=1e-14)
    # Another basic rack: C_B = [1 + 0.5 (1.2 − 1.4)] [1 − 0.02 (20 − 25)] per member.
    p25 = gears.GearPair(
        gears.Gear(20, 3e-3, 25 * deg, 0.02, dedendum=1.4),
        gears.Gear(31, 3e-3, 25 * deg, 0.02, dedendum=1.4),
    )
    assert p25.basic_rack_factor() == pytest.approx(0.9 * 1.1, rel=1e-14)


def test_light_load_correction():
    pair = spur_pair()
    c = pair.single_stiffness()
    assert pair.single_stiffness(load_per_width=2e5) == c  # >= 100 N/mm: none
    assert pair.single_stiffness(load_per_width=1e5) == c
    assert pair.single_stiffness(load_per_width=4e4) == pytest.approx(c * 0.4**0.25, rel=1e-14)
    assert pair.mesh_stiffness_iso(load_per_width=4e4) == pytest.approx(
        pair.mesh_stiffness_iso() * 0.4**0.25, rel=1e-14
    )


@pytest.mark.parametrize("ratio", [2.0, 1.6, 2.5])
def test_rectangular_wave_mean_and_fourier_coefficients(ratio):
    pair = spur_pair()
    eps, p = pair.contact_ratio, pair.mesh_period
    wave = pair.rectangular_wave(ratio)
    assert wave.mean == pytest.approx(pair.mean_mesh_stiffness(), rel=1e-14)
    k_s = pair.mean_mesh_stiffness() / ((eps - 1) * ratio + 2 - eps)
    # Levels: ratio k_s in double contact ([0, (eps-1) p) of each period), k_s in single.
    assert wave.mesh([0.01 * p, 0.7 * p, 5.9 * p]) == pytest.approx(
        [ratio * k_s, k_s, k_s], rel=1e-13
    )
    # Fourier: c_n = (ratio − 1) k_s (1 − e^{−i 2π n d}) / (i 2π n), d = eps − 1.
    n = np.arange(1, 12)
    d = eps - 1
    closed = (ratio - 1) * k_s * (1 - np.exp(-2j * np.pi * n * d)) / (2j * np.pi * n)
    c = wave.harmonics(n)
    assert np.allclose(c, closed, rtol=0, atol=1e-10 * k_s)
    assert abs(wave.harmonics([0])[0] - pair.mean_mesh_stiffness()) < 1e-10 * k_s
    # And the same from an FFT of the sampled wave (midpoints of 2^14 cells).
    N = 1 << 14
    samples = wave.mesh((np.arange(N) + 0.5) * p / N)
    fft = np.fft.rfft(samples) / N * np.exp(1j * np.pi * np.arange(N // 2 + 1) / N)
    assert np.allclose(fft[1:12], closed, atol=2e-3 * k_s)


def test_unscaled_wave_uses_the_single_pair_stiffness():
    pair = spur_pair()
    wave = pair.rectangular_wave(scaled=False)
    assert wave.maximum == pytest.approx(pair.pair_stiffness(), rel=1e-14)
    assert wave.mean == pytest.approx(pair.pair_stiffness() * pair.contact_ratio, rel=1e-14)


def test_mesh_table_periodic_interpolation():
    p = 2 * math.pi / 20
    x = np.array([0.0, 0.2, 0.45, 0.7, 0.85]) * p
    y = np.array([3.0, 3.6, 2.4, 2.2, 2.8]) * 1e8
    for eps in (None, 1.0, 1.6, 2.3):
        t = gears.mesh_table(x, y, p, contact_ratio=eps)
        assert t.contact_ratio == pytest.approx(1.0 if eps is None else eps)
        # The pairs' sum is the table at its points, in every period...
        for shift in (0.0, 3 * p, -2 * p):
            assert t.mesh(x + shift) == pytest.approx(y, rel=1e-12)
        # ...and smooth across the period's end (C1: value and slope).
        h = 1e-7 * p
        left, right = t.mesh([p - h, p - 2 * h]), t.mesh([p + h, p + 2 * h])
        assert left[0] == pytest.approx(right[0], rel=1e-6)
        slope_l, slope_r = (left[0] - left[1]) / h, (right[1] - right[0]) / h
        assert slope_l == pytest.approx(slope_r, rel=1e-4, abs=1e-3 * 1e8 / p)
    with pytest.raises(ValueError, match="phases must increase"):
        gears.mesh_table([0.0, 0.5 * p, 1.2 * p], [1e8, 1e8, 1e8], p)
    with pytest.raises(ValueError, match="positive"):
        gears.mesh_table([0.0, 0.2, 0.25], [1e8, -1.0, 1e8], p)


def test_slicing_converges_to_a_smooth_stiffness():
    beta = 20 * deg
    pair = gears.GearPair(
        gears.Gear(23, 2e-3, 20 * deg, 0.018, helix_angle=beta),
        gears.Gear(41, 2e-3, 20 * deg, 0.018, helix_angle=beta),
    )
    p = pair.mesh_period
    phi = np.linspace(0.0, p, 4001)
    prev, diffs = None, []
    for n in (5, 10, 20, 40, 80):
        k = pair.sliced_stiffness(n)
        assert k.mean == pytest.approx(pair.mean_mesh_stiffness(), rel=1e-12)
        assert k.contact_ratio == pytest.approx(
            pair.contact_ratio + pair.overlap_ratio * (n - 1) / n
        )
        km = k.mesh(phi)
        if prev is not None:
            diffs.append(np.max(np.abs(km - prev)))
        prev = km
    # Each doubling about halves the staircase's distance to its limit.
    assert all(b < 0.6 * a for a, b in zip(diffs, diffs[1:]))
    assert diffs[-1] < 0.02 * pair.mean_mesh_stiffness()
    # Every step is below the mesh element's event threshold at 20 slices.
    k20 = pair.sliced_stiffness(20)
    steps = np.abs(np.diff(k20.mesh(np.linspace(0, p, 200001))))
    assert steps.max() < 0.05 * k20.mean


def test_error_profile():
    pair = spur_pair()
    wave = pair.rectangular_wave()
    L = wave.contact_length
    s = np.linspace(0.0, L, 7)
    e = 3e-6 * np.sin(np.pi * s / L) ** 2
    w = wave.with_error(s, e)
    assert w.error_at(s) == pytest.approx(e, abs=1e-18)
    assert w.mean == pytest.approx(wave.mean, rel=1e-14)
    # Continuous at its knots.
    for knot in w.knots[1:-1]:
        assert w.error_at(knot - 1e-12) == pytest.approx(w.error_at(knot + 1e-12), abs=1e-15)


def test_reprs_rebuild_equal_objects():
    pair = gears.GearPair(
        gears.Gear(20, 3e-3, 20 * deg, 0.02, profile_shift=0.2),
        gears.Gear(31, 3e-3, 20 * deg, 0.021),
        centre_distance=0.078,
    )
    scope = {"gearcore": gc}
    assert eval(repr(pair), scope) == pair
    k = pair.rectangular_wave(1.7).with_error([0.0, 0.1, 0.3], [1e-6, 0.0, 2e-6])
    assert eval(repr(k), scope) == k
    d = gears.ToothDefect("gear", 4, 0.003, depth=2e-6)
    assert eval(repr(d), scope) == d


@pytest.mark.parametrize("teeth", [20.5, "20", True, None])
def test_non_integer_teeth(teeth):
    with pytest.raises(ValueError, match="teeth must be an integer"):
        gears.Gear(teeth, 3e-3, 20 * deg, 0.02)


def test_bad_gear_arguments():
    assert gears.Gear(20.0, 3e-3, 20 * deg, 0.02).teeth == 20
    with pytest.raises(ValueError, match="too few teeth"):
        gears.Gear(3, 3e-3, 20 * deg, 0.02)
    for b in (0.0, -0.01):
        with pytest.raises(ValueError, match="face_width must be positive"):
            gears.Gear(20, 3e-3, 20 * deg, b)
    with pytest.raises(ValueError, match=r"pressure_angle .*gearcore.units.deg"):
        gears.Gear(20, 3e-3, 20, 0.02)
    with pytest.raises(ValueError, match="module"):
        gears.Gear(20, 0.0, 20 * deg, 0.02)
    with pytest.raises(ValueError, match="same module"):
        gears.GearPair(gears.Gear(20, 3e-3, 20 * deg, 0.02), gears.Gear(31, 2e-3, 20 * deg, 0.02))


def test_contact_ratio_below_one_is_rejected():
    p = gears.Gear(20, 3e-3, 20 * deg, 0.02, addendum=0.5)
    g = gears.Gear(31, 3e-3, 20 * deg, 0.02, addendum=0.5)
    with pytest.raises(ValueError, match=r"contact ratio eps_alpha = 0\.\d+ < 1"):
        gears.GearPair(p, g)
    with pytest.raises(ValueError, match="contact_ratio must be at least 1"):
        gears.rectangular_wave(0.95, 0.3, mean=1e8)
    with pytest.raises(ValueError, match="contact ratio must be at least 1"):
        gears.PairStiffness(0.3, [0.0, 0.25], [[1e8, 0, 0, 0]])


def test_interference_is_rejected():
    with pytest.raises(ValueError, match="interference"):
        spur_pair(8, 80, x1=0.0)
    with pytest.raises(ValueError, match="undercut"):
        gears.GearPair(gears.Gear(10, 3e-3, 20 * deg, 0.02), gears.Rack(3e-3, 20 * deg, 0.02))


def test_tooth_defect_arguments():
    with pytest.raises(ValueError, match="gear must be 'pinion' or 'gear'"):
        gears.ToothDefect("wheel", 1, 1e-3)
    with pytest.raises(ValueError, match="tooth must be a non-negative integer"):
        gears.ToothDefect("pinion", 1.5, 1e-3)
    with pytest.raises(ValueError, match="width must be positive"):
        gears.ToothDefect("pinion", 1, 0.0)


@given(
    z1=st.integers(14, 60),
    z2=st.integers(14, 150),
    x1=st.floats(0.0, 0.5),
    x2=st.floats(-0.2, 0.5),
    beta=st.floats(0.0, 30.0),
    ratio=st.floats(1.2, 3.0),
)
def test_geometry_identities_and_wave_mean(z1, z2, x1, x2, beta, ratio):
    m_n, b = 2e-3, 0.02
    try:
        pair = gears.GearPair(
            gears.Gear(z1, m_n, 20 * deg, b, beta * deg, x1),
            gears.Gear(z2, m_n, 20 * deg, b, beta * deg, x2),
        )
    except ValueError:
        return  # interference or eps_alpha < 1 for this combination: rejected, fine
    alpha_t = pair.pinion.transverse_pressure_angle
    a_ref = (z1 + z2) * pair.pinion.transverse_module / 2
    # a_w cos α_wt = a cos α_t (ISO 21771, Eq. 60); the base pitch is common.
    assert pair.centre_distance * math.cos(pair.working_pressure_angle) == pytest.approx(
        a_ref * math.cos(alpha_t), rel=1e-12
    )
    assert pair.pinion.base_pitch == pytest.approx(pair.gear.base_pitch, rel=1e-12)
    assert pair.contact_ratio >= 1.0
    if pair.contact_ratio < 2.0:
        wave = pair.rectangular_wave(ratio)
        assert wave.mean == pytest.approx(pair.mean_mesh_stiffness(), rel=1e-12)
        assert np.mean(wave.mesh(np.linspace(0, pair.mesh_period, 20001)[:-1])) == pytest.approx(
            wave.mean, rel=2e-4
        )
