"""The surrogate whose rocking phase is matched to the uplifted frequencies
(``model="surrogate-uplifted"``, rockflex.model.reduction): its eigenvalues against the
full model's by two methods, the limit k = N, energy and bad input. How it fares against
the full model over the FEMA P695 suites is measured by the paper report's frontier
(rockflex.paper.section6; docs/surrogate-accuracy.md)."""
import numpy as np
import pytest
import scipy.linalg

import rockflex as rf
from rockflex.errors import InputError
from rockflex.io.systems import preset, system_from_dict
from rockflex.model.buildings import Building
from rockflex.model.hybrid import HybridSystem
from rockflex.model.reduction import matched_coupling, modal_coupling, rocking_coupling
from rockflex.model.rocking import Podium
from rockflex.model.uplifted import uplifted_modes

SCALES = (1.0, 1.0, 1.0, 0.5)
"""Northridge scale of each of :func:`_systems`: they all rock and none overturns."""


def _systems():
    building = {"kind": "shear", "stories": 8, "period": 0.8, "story_height": 3.0, "story_mass": 1e5,
                "damping": 0.05}
    return [system_from_dict(preset("section4-foundation")),
            system_from_dict(preset("section4-podium")),
            system_from_dict({"building": building, "base": {"kind": "foundation", "aspect_ratio": 7.0}}),
            system_from_dict({"building": {**building, "kind": "flexural"},
                              "base": {"kind": "podium", "column_half_height": 1.5, "aspect_ratio": 6.0}})]


@pytest.mark.parametrize("system", _systems(), ids=["foundation", "podium", "shear-8", "flexural-podium"])
@pytest.mark.parametrize("k", [1, 2, 3])
def test_matched_rocking_phase_has_the_full_models_lowest_eigenvalues(system, k):
    """The reduced pencil's k + 1 eigenvalues equal the full model's λ_0 and ω*_1² … ω*_k²
    as the secular equation (Eq 28 / Eq 30, Brent's method) gives them — a method
    independent of the LAPACK eigenvalues the matching used."""
    hs = HybridSystem(system, k, coupling=matched_coupling(system, k))
    lam = np.sort(scipy.linalg.eigh(hs.K, hs.M, eigvals_only=True))
    up = uplifted_modes(system)
    target = np.concatenate([[up.rocking_eigenvalue], up.frequencies[:k] ** 2])
    np.testing.assert_allclose(lam, target, rtol=1e-9)
    # the plain k-mode model misses them (the correction is not empty): ω*_k too high
    ref = HybridSystem(system, k)
    plain = np.sort(scipy.linalg.eigh(ref.K, ref.M, eigvals_only=True))
    assert plain[k] > target[k] * (1 + 1e-4)
    # and only I and c moved: the rest phase, K_θ, the excitation and M_o are the true ones
    np.testing.assert_array_equal(hs.K, ref.K)
    np.testing.assert_array_equal(hs.e, ref.e)
    np.testing.assert_array_equal(hs.A[0], ref.A[0])
    np.testing.assert_array_equal(hs.outputs, ref.outputs)
    assert hs.M[0, 0] < ref.M[0, 0] and np.all(np.abs(hs.M[0, 1:]) < np.abs(ref.M[0, 1:]))


@pytest.mark.parametrize("system", _systems()[:2], ids=["foundation", "podium"])
def test_the_correction_vanishes_with_all_modes(system):
    """k = N: the true inertia and coupling solve the matching equations, so the matched
    model is the full model (to round-off), in its numbers and in its response."""
    n = system.building.stories
    c = matched_coupling(system, n)
    true = modal_coupling(system, n)
    assert c.inertia == pytest.approx(true.inertia, rel=1e-10)
    np.testing.assert_allclose(c.coupling, true.coupling, rtol=1e-8)
    rec = rf.get_record("Northridge")
    full = rf.simulate(system, rec, model="full", series=False)
    matched = rf.simulate(system, rec, model="surrogate-uplifted", modes=n, series=False)
    assert full.uplifts > 0
    for q in ("theta_max", "roof_displacement_max", "base_shear_max"):
        assert getattr(matched, q) == pytest.approx(getattr(full, q), rel=1e-7), q
    assert (matched.uplifts, matched.impacts) == (full.uplifts, full.impacts)


def test_one_story_building_is_its_own_2dof():
    """N = 1: the 2DOF is the full model, and the matched coupling is the true one."""
    building = {"kind": "shear", "stories": 1, "period": 0.3, "story_height": 3.0, "story_mass": 1e5}
    s = system_from_dict({"building": building, "base": {"kind": "foundation", "aspect_ratio": 4.0}})
    c, true = matched_coupling(s, 1), modal_coupling(s, 1)
    assert c.inertia == pytest.approx(true.inertia, rel=1e-12)
    np.testing.assert_allclose(c.coupling, true.coupling, rtol=1e-10)


@pytest.mark.parametrize("system, scale", zip(_systems(), SCALES),
                         ids=["foundation", "podium", "shear-8", "flexural-podium"])
def test_energy_balance_holds(system, scale):
    """Eq 4 = Eq 5 for the matched model: its rocking phase is a mechanical system of its own
    (symmetric positive-definite M), and the kinetic energy is continuous at uplift (θ̇ = 0)."""
    rec = rf.get_record("Northridge", scale=scale)
    r = rf.simulate(system, rec, model="surrogate-uplifted", modes=1)
    assert r.uplifts > 0 and not r.overturned
    assert r.energy_balance_error < 1e-8


def test_a_mode_that_does_not_couple_stays_uncoupled():
    """A symmetric two-story podium building whose second mode (1, −1) has no
    participation (L^h = 0, so c = 2H L^h = 0): its ω_2 is an eigenvalue of the rocking
    phase whatever the coupling, and the matched coupling leaves that mode uncoupled."""
    b = Building(np.array([1e5, 1e5]), 1e8 * np.array([[2.0, -1.0], [-1.0, 2.0]]), np.array([3.0, 6.0]))
    s = Podium(b, 4, 1.5, 0.3, 1e4, 1e5)
    c = matched_coupling(s, 2)
    assert abs(c.coupling[1]) < 1e-6 * abs(c.coupling[0])
    hs = HybridSystem(s, 2, coupling=c)
    lam = np.sort(scipy.linalg.eigh(hs.K, hs.M, eigvals_only=True))
    M, _, K, _ = s.generalized_matrices(2)
    full = np.sort(scipy.linalg.eigh(K, M, eigvals_only=True))
    np.testing.assert_allclose(lam, full, rtol=1e-10)
    with pytest.raises(InputError, match="coupling"):
        rocking_coupling(s, 1, "bogus")
    with pytest.raises(InputError, match="modes"):
        HybridSystem(s, 2, coupling=matched_coupling(s, 1))


def test_simulate_names_the_models():
    s = system_from_dict(preset("section4-foundation"))
    rec = rf.get_record("Northridge")
    with pytest.raises(InputError, match="surrogate-uplifted"):
        rf.simulate(s, rec, model="bogus")
    r = rf.simulate(s, rec, model="surrogate-uplifted", modes=2, series=False)
    assert (r.model, r.modes) == ("surrogate-uplifted", 2)
    assert r.summary()["model"] == "surrogate-uplifted"
