"""Rocking foundation (§2.1), rocking podium (§2.3) and their rocking-phase matrices."""
import numpy as np
import pytest
import scipy.linalg

import rockflex as rf
from conftest import nonuniform_custom
from rockflex.constants import G


def test_foundation_quantities_by_hand(custom_building):
    b = custom_building
    B, mb = 2.3, 7.0e4
    f = rf.Foundation(b, B, mb)
    m, h = b.mass, b.heights
    I = sum(mi * (hi**2 + B**2) for mi, hi in zip(m, h)) + mb * B**2
    L0 = sum(mi * hi for mi, hi in zip(m, h))
    mt = m.sum() + mb
    assert f.inertia == pytest.approx(I, rel=1e-14)
    assert f.L0 == pytest.approx(L0, rel=1e-14)
    assert f.total_mass == pytest.approx(mt, rel=1e-14)
    assert f.resisting_moment == pytest.approx(mt * G * B, rel=1e-14)
    assert f.p2 == pytest.approx(-L0 * G / I, rel=1e-14)
    assert f.overturning_angle == pytest.approx(mt * B / L0, rel=1e-14)


def test_podium_quantities_by_hand(custom_building):
    b = custom_building
    nc, H, B, mc, mb = 6, 1.7, 0.3, 2.0e3, 9.0e4
    p = rf.Podium(b, nc, H, B, mc, mb)
    ms = b.mass.sum()
    R2 = H**2 + B**2
    Mth = nc * mc + 2 * mb + 2 * ms
    Ip = 4 / 3 * nc * mc * R2 + 4 * mb * R2 + 4 * ms * R2
    alpha = np.arctan(B / H)
    r = 1 - 2 * np.sin(alpha) ** 2 * (nc * mc + 4 * mb + 4 * ms) / (4 / 3 * nc * mc + 4 * mb + 4 * ms)
    assert p.M_theta == pytest.approx(Mth, rel=1e-14)
    assert p.inertia == pytest.approx(Ip, rel=1e-14)
    assert p.p2 == pytest.approx(-Mth * G * H / Ip, rel=1e-14)
    assert p.alpha == pytest.approx(alpha, rel=1e-14)
    assert p.R == pytest.approx(np.sqrt(R2), rel=1e-14)
    assert p.restitution == pytest.approx(r, rel=1e-14)
    assert p.overturning_angle == pytest.approx(B / H, rel=1e-14)
    assert p.resisting_moment == pytest.approx(Mth * G * B, rel=1e-14)


def test_restitution_limits():
    # erratum 5: Housner's block without cap or superstructure; massless columns
    light = rf.Building([1e-9], [[1.0]], [3.0])
    H, B = 2.0, 0.25
    alpha = np.arctan(B / H)
    block = rf.Podium(light, 4, H, B, 1.0e4, 0.0)
    assert block.restitution == pytest.approx(1 - 1.5 * np.sin(alpha) ** 2, rel=1e-9)
    frame = rf.Podium(rf.uniform_building("shear", 3, 0.5), 4, H, B, 0.0, 1e5)
    assert frame.restitution == pytest.approx(1 - 2 * np.sin(alpha) ** 2, rel=1e-14)


@pytest.mark.parametrize("name, p2, ratio", [
    ("section4-foundation", -0.45, 0.11),     # massless base (DESIGN.md §1 note 10)
    ("section3-foundation", -0.44, 0.12),     # base of one floor mass
    ("section4-podium", -0.47, 0.09),
])
def test_paper_presets(name, p2, ratio):
    s = rf.load_system(name)
    assert s.p2 == pytest.approx(p2, abs=0.006)
    assert s.resisting_moment / s.inertia == pytest.approx(ratio, abs=0.006)
    assert s.building.modes.periods[0] == pytest.approx(1.0)
    assert s.aspect_ratio == pytest.approx(5.0)


def test_section3_podium_frequency_ratio_range():
    # story-high columns: p/ω_1 spans about 0.11–1.15 for T_1 = 0.4–4 s (paper: 0.12–1.2)
    d = rf.preset("section3-podium")
    values = []
    for T in (0.4, 4.0):
        d["building"]["period"] = T
        s = rf.system_from_dict(d)
        values.append(np.sqrt(-s.p2) / s.building.modes.frequencies[0])
    assert values[0] == pytest.approx(0.115, abs=0.01)
    assert values[1] == pytest.approx(1.15, abs=0.03)


def _systems():
    b = nonuniform_custom(7, seed=5)
    return [rf.Foundation(b, 1.9, 5e4), rf.Podium(b, 4, 1.5, 0.3, 3e3, 8e4),
            rf.Foundation(rf.uniform_building("flexural", 12, 1.4), 4.0, 1e5)]


@pytest.mark.parametrize("system", _systems(), ids=["foundation", "podium", "flexural-foundation"])
def test_all_modes_is_the_physical_system(system):
    """Eq 12 / Eq 23 with k = N is a congruence of Eq 3 / Eq 20 by u = Ψ D."""
    Mp, Cp, Kp, ep = system.physical_matrices()
    Mm, Cm, Km, em = system.modal_matrices()
    n = system.building.stories
    T = scipy.linalg.block_diag([[1.0]], system.building.modes.modal_vectors)
    for a, b in ((Mp, Mm), (Cp, Cm), (Kp, Km)):
        np.testing.assert_allclose(T.T @ a @ T, b, rtol=1e-9, atol=1e-9 * np.abs(b).max())
    np.testing.assert_allclose(T.T @ ep, em, rtol=1e-10)
    # same eigenvalues
    ev_p = np.sort(scipy.linalg.eigh(Kp, Mp, eigvals_only=True))
    ev_m = np.sort(scipy.linalg.eigh(Km, Mm, eigvals_only=True))
    np.testing.assert_allclose(ev_m, ev_p, rtol=1e-8)
    # same response to a harmonic force f e^{iΩt} applied in physical coordinates
    rng = np.random.default_rng(1)
    f = rng.normal(size=n + 1)
    for Om in (0.7, 9.0):
        xp = np.linalg.solve(Kp - Om**2 * Mp + 1j * Om * Cp, f)
        xm = T @ np.linalg.solve(Km - Om**2 * Mm + 1j * Om * Cm, T.T @ f)
        np.testing.assert_allclose(xm, xp, rtol=1e-9, atol=1e-12 * np.abs(xp).max())


def test_truncated_modal_matrices_keep_the_leading_block():
    s = _systems()[0]
    M, C, K, e = s.modal_matrices()
    M2, C2, K2, e2 = s.modal_matrices(2)
    np.testing.assert_array_equal(M2, M[:3, :3])
    np.testing.assert_array_equal(K2, K[:3, :3])
    np.testing.assert_array_equal(e2, e[:3])
    with pytest.raises(rf.InputError, match="modes"):
        s.modal_matrices(0)
    with pytest.raises(rf.InputError, match="modes"):
        s.modal_matrices(8)
