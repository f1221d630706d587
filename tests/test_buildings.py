"""Fixed-base buildings and their modal properties (paper Eqs 8–14)."""
import numpy as np
import pytest

import rockflex as rf
from conftest import nonuniform_custom
from rockflex.model.buildings import modal_properties


@pytest.mark.parametrize("kind", ["shear", "flexural"])
@pytest.mark.parametrize("period", [0.4, 1.0, 3.7])
def test_uniform_building_has_the_requested_period(kind, period):
    b = rf.uniform_building(kind, 8, period)
    assert b.modes.periods[0] == pytest.approx(period, rel=1e-12)
    assert np.all(np.diff(b.modes.frequencies) > 0)


def test_shear_building_frequencies_match_the_closed_form():
    # uniform shear building: ω_n ∝ sin((2n − 1)π / (2(2N + 1)))
    n = 12
    b = rf.uniform_building("shear", n, 1.0)
    s = np.sin((2 * np.arange(1, n + 1) - 1) * np.pi / (2 * (2 * n + 1)))
    np.testing.assert_allclose(b.modes.frequencies / b.modes.frequencies[0], s / s[0], rtol=1e-11)


def test_flexural_building_approaches_the_continuous_cantilever():
    # Euler–Bernoulli cantilever: ω_2/ω_1 = (4.6941/1.8751)² = 6.2669; lumped 30 floors
    # (end mass halved would match better; uniform floors converge from above)
    b = rf.uniform_building("flexural", 30, 1.0)
    w = b.modes.frequencies
    assert w[1] / w[0] == pytest.approx(6.2669, rel=5e-3)
    assert w[2] / w[0] == pytest.approx(17.547, rel=5e-3)


def test_frame_building_spans_flexural_to_shear():
    shear = rf.uniform_building("shear", 10, 1.0).modes.frequencies
    flex = rf.uniform_building("flexural", 10, 1.0).modes.frequencies
    soft = rf.uniform_building("frame", 10, 1.0, beam_column_ratio=1e-9).modes.frequencies
    stiff = rf.uniform_building("frame", 10, 1.0, beam_column_ratio=1e9).modes.frequencies
    np.testing.assert_allclose(soft, flex, rtol=1e-6)
    np.testing.assert_allclose(stiff, shear, rtol=1e-6)
    mid = rf.uniform_building("frame", 10, 1.0, beam_column_ratio=0.125).modes.frequencies
    # intermediate ρ: higher-mode ratios in between (Chopra Fig 18.x trend)
    assert shear[1] / shear[0] < mid[1] / mid[0] < flex[1] / flex[0]


def test_modal_properties_do_not_depend_on_eigenvector_scaling(custom_building):
    b = custom_building
    ref = b.modes
    scale = np.array([3.0, -0.2, 17.0, -1.0, 0.01, 5.5])
    other = modal_properties(b.mass, b.stiffness, b.heights, shapes=ref.shapes * scale)
    for name in ("frequencies", "effective_mass", "effective_height"):
        np.testing.assert_allclose(getattr(other, name), getattr(ref, name), rtol=1e-12)
    # Γ_n φ_n (the floor displacement per unit D_n) is scaling-free too
    np.testing.assert_allclose(other.modal_vectors, ref.modal_vectors, rtol=1e-11, atol=1e-14)
    np.testing.assert_allclose(other.gamma_theta[:, None] * other.shapes.T,
                               ref.gamma_theta[:, None] * ref.shapes.T, rtol=1e-11, atol=1e-12)


@pytest.mark.parametrize("make", [lambda: rf.uniform_building("shear", 7, 0.9),
                                  lambda: rf.uniform_building("flexural", 9, 1.3),
                                  lambda: rf.uniform_building("frame", 5, 0.5, beam_column_ratio=0.3),
                                  lambda: nonuniform_custom(11, seed=3)])
def test_modal_identities(make):
    b = make()
    md = b.modes
    assert md.effective_mass.sum() == pytest.approx(b.total_mass, rel=1e-12)
    assert (md.effective_mass * md.effective_height).sum() == pytest.approx(b.mass @ b.heights, rel=1e-12)
    # erratum 4: Φ⁻¹ ι_h = Γ_θ for any mass distribution (and Ψ h* = ι_h)
    np.testing.assert_allclose(np.linalg.solve(md.shapes, b.heights), md.gamma_theta, rtol=1e-10)
    np.testing.assert_allclose(md.modal_vectors @ md.effective_height, b.heights, rtol=1e-10)
    # Eq 17 holds only when ΦᵀΦ is diagonal; the non-uniform custom building shows why it is wrong there
    eq17 = (md.shapes.T @ b.heights) / np.einsum("in,in->n", md.shapes, md.shapes)
    if np.ptp(b.mass) > 0:
        assert not np.allclose(eq17, md.gamma_theta, rtol=1e-3)


def test_damping_is_modal_superposition(custom_building):
    b = custom_building
    md = b.modes
    c_modal = md.shapes.T @ b.damping_matrix @ md.shapes
    np.testing.assert_allclose(c_modal, np.diag(2 * b.damping * md.frequencies), atol=1e-9 * c_modal.max())


def test_custom_period_rescales_stiffness(custom_building):
    b = custom_building.with_period(2.0)
    assert b.modes.periods[0] == pytest.approx(2.0, rel=1e-12)
    np.testing.assert_allclose(b.stiffness,
                               custom_building.stiffness * (custom_building.modes.periods[0] / 2.0) ** 2,
                               rtol=1e-12, atol=0)
