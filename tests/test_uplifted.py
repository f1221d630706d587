"""Uplifted vibration properties (§2.5): secular equations beside the eigenproblem."""
import numpy as np
import pytest
import scipy.linalg

import rockflex as rf
from conftest import nonuniform_custom
from rockflex.studies.frequency_study import frequency_ratios


def _cases():
    out = []
    for n in (1, 2, 5, 10, 20, 35, 50):
        for kind in ("shear", "flexural"):
            b = rf.uniform_building(kind, n, 0.1 * n if kind == "shear" else 0.08 * n + 0.2)
            out.append((f"{kind}{n}-foundation", rf.Foundation(b, b.modes.effective_height[0] / 6.0, 1e5)))
            out.append((f"{kind}{n}-podium", rf.Podium(b, 4, 1.5, 0.25, 2.5e3, 1e5)))
    fr = rf.uniform_building("frame", 25, 2.0, beam_column_ratio=0.2)
    out.append(("frame25-foundation", rf.Foundation(fr, 6.0, 0.0)))
    cu = nonuniform_custom(30, seed=7)
    out.append(("custom30-podium", rf.Podium(cu, 3, 2.0, 0.4, 1e4, 2e5)))
    out.append(("custom30-foundation", rf.Foundation(cu, 3.0, 2e5)))
    return out


CASES = _cases()


@pytest.mark.parametrize("system", [c[1] for c in CASES], ids=[c[0] for c in CASES])
def test_secular_equation_agrees_with_eigenproblem(system):
    up = rf.uplifted_modes(system)
    assert up.max_relative_difference < 1e-9
    w = up.fixed_frequencies
    # one uplifted frequency in each interval (ω_n, ω_{n+1}) (a mode that barely couples
    # to the rocking can sit on ω_n to round-off)
    assert np.all(up.frequencies >= w)
    assert np.all(up.frequencies[:-1] < w[1:])
    # the rocking mode: negative, below p² (uplift makes it more unstable)
    assert up.rocking_eigenvalue < system.p2 < 0


@pytest.mark.parametrize("system", [c[1] for c in CASES if c[1].building.stories <= 20],
                         ids=[c[0] for c in CASES if c[1].building.stories <= 20])
def test_mode_shapes_solve_the_physical_eigenproblem(system):
    up = rf.uplifted_modes(system)
    M, _, K, _ = system.physical_matrices()
    lam = np.concatenate([[up.rocking_eigenvalue], up.frequencies**2])
    phi = up.shapes
    resid = K @ phi - M @ phi * lam
    scale = np.abs(K @ phi).max(axis=0) + np.abs(M @ phi * lam).max(axis=0)
    assert np.all(np.abs(resid).max(axis=0) / scale < 1e-9)
    np.testing.assert_allclose(phi.T @ M @ phi, np.eye(lam.size), atol=1e-8)
    # and the physical-coordinate eigenproblem (Eq 3 / Eq 20) gives the same frequencies
    ev = np.sort(scipy.linalg.eigh(K, M, eigvals_only=True))
    np.testing.assert_allclose(ev, lam, rtol=1e-7)


# ---- §3: the paper's qualitative findings -------------------------------------------

ARS_F = np.array([2.5, 5.0, 10.0, 15.0, 20.0])
PERIODS = np.array([0.4, 1.0, 2.0, 4.0])


@pytest.fixture(scope="module")
def foundation_grids():
    return {kind: frequency_ratios(kind, 10, "foundation", ARS_F, PERIODS) for kind in ("shear", "flexural")}


def test_flexural_ratios_exceed_shear_ratios_for_slender_buildings(foundation_grids):
    s, f = foundation_grids["shear"].ratio, foundation_grids["flexural"].ratio
    slender = dict(aspect_ratio=slice(10, None))
    assert bool((f.sel(**slender) > s.sel(**slender)).all())
    # and for the first mode already from h*/B = 5 (at T_1 up to 2 s)
    assert bool((f.sel(mode=1, aspect_ratio=slice(5, None), period=slice(None, 2.0))
                 > s.sel(mode=1, aspect_ratio=slice(5, None), period=slice(None, 2.0))).all())


def test_flexural_foundation_first_mode_approaches_four(foundation_grids):
    r = foundation_grids["flexural"].ratio.sel(aspect_ratio=20.0)
    assert 3.8 < float(r.sel(mode=1).max()) < 4.5
    assert float(r.sel(mode=2).min()) > 2.0


def test_shear_foundation_second_mode_near_one_point_six(foundation_grids):
    r2 = foundation_grids["shear"].ratio.sel(mode=2, aspect_ratio=20.0)
    assert float(np.abs(r2 - 1.6).max()) < 0.05


def test_ratios_reach_a_plateau(foundation_grids):
    for kind in ("shear", "flexural"):
        r = foundation_grids[kind].ratio
        step_lo = np.abs(r.sel(aspect_ratio=5.0) - r.sel(aspect_ratio=2.5))
        step_hi = np.abs(r.sel(aspect_ratio=20.0) - r.sel(aspect_ratio=15.0))
        rel_hi = step_hi / r.sel(aspect_ratio=15.0)
        modes = [1, 2] if kind == "shear" else [1]
        assert float(rel_hi.sel(mode=modes).max()) < 0.03
        assert bool((step_hi.sel(mode=modes) < 0.2 * step_lo.sel(mode=modes)).all())
    # the flexural second mode is still rising at h*/B = 20; it levels off later
    far = (frequency_ratios("flexural", 10, "foundation", [40.0, 80.0, 160.0], [1.0])
           .ratio.sel(mode=2, period=1.0).values)
    assert far[2] / far[1] - 1 < 0.005
    assert far[1] / far[0] - 1 < 0.02


@pytest.mark.parametrize("stories", [5, 10, 15])
@pytest.mark.parametrize("kind", ["shear", "flexural"])
def test_podium_second_mode_and_p_over_omega(kind, stories):
    ds = frequency_ratios(kind, stories, "podium", [3.0, 6.0, 9.0, 15.0], [0.4, 1.0, 2.0, 4.0])
    r2 = ds.ratio.sel(mode=2)
    assert 1.08 < float(r2.min()) and float(r2.max()) < 1.33
    r1 = ds.ratio.sel(mode=1)
    # p/ω_1 (set by T_1) moves ω_1*/ω_1 more than H/B does
    along_period = float((r1.max("period") - r1.min("period")).mean())
    along_aspect = float((r1.max("aspect_ratio") - r1.min("aspect_ratio")).mean())
    assert along_period > 2 * along_aspect
    assert bool((r1 > 1.1).all()) and float(r1.max()) < 2.0


@pytest.mark.parametrize("gamma, eta", [(1.0, 10.0), (20.0, 10.0), (10.0, 5.0), (10.0, 20.0)])
def test_podium_variants_keep_the_conclusions(gamma, eta):
    ds = frequency_ratios("shear", 10, "podium", [3.0, 15.0], [0.4, 4.0], gamma=gamma, eta=eta)
    r2 = ds.ratio.sel(mode=2)
    assert 1.05 < float(r2.min()) and float(r2.max()) < 1.35
