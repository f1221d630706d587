"""rockflex.model.linalg against the scipy.linalg calls it replaces on the simulation path:
``eigh(k, diag(m))`` and ``matrix_balance(A, permute=False)``."""
from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from rockflex.io.systems import PRESETS, load_system
from rockflex.model.buildings import frame_stiffness, shear_stiffness, uniform_building
from rockflex.model.gravity import geometric_stiffness, with_gravity
from rockflex.model.hybrid import ROCK, HybridSystem
from rockflex.model.linalg import balance_scaling, eigh_diagonal_mass
from rockflex.model.rocking import Foundation, Podium


def _buildings():
    rng = np.random.default_rng(15)
    for n in (1, 2, 3, 10, 25, 40):
        for k in (shear_stiffness(n) * 3.7e8, frame_stiffness(n, 3.0, 0.0) * 1e9,
                  frame_stiffness(n, 3.0, 0.125) * 1e9, frame_stiffness(n, 3.5, 8.0)):
            yield k, np.full(n, 1.0e5)
        m = rng.uniform(0.5e5, 2.0e5, n)
        k = shear_stiffness(n) * 4.0e8
        yield k, m
        yield k - geometric_stiffness(m, 3.0 * np.arange(1, n + 1)), m


@pytest.mark.parametrize("k,m", list(_buildings()))
def test_the_modes_are_scipy_generalized_eigh(k, m):
    omega2, shapes = eigh_diagonal_mass(k, m)
    ref, ref_shapes = scipy.linalg.eigh(k, np.diag(m))
    np.testing.assert_allclose(omega2, ref, rtol=1e-12, atol=0.0)
    assert np.all(np.diff(omega2) > 0.0)
    np.testing.assert_allclose(shapes.T @ (m[:, None] * shapes), np.eye(m.size), atol=1e-12)
    # each shape is scipy's, same sign (sign conventions are kept)
    scale = np.abs(ref_shapes).max()
    np.testing.assert_allclose(shapes, ref_shapes, rtol=0.0, atol=1e-9 * scale)


def _systems():
    for name in PRESETS:
        s = load_system(name)
        yield name, s
        yield f"{name} p-delta", with_gravity(s, "p-delta")
    for kind in ("shear", "flexural"):
        for n, period in ((3, 0.3), (20, 2.0), (40, 4.0)):
            b = uniform_building(kind, n, period)
            h1 = float(b.modes.effective_height[0])
            yield f"{kind} {n} on a foundation", Foundation(b, h1 / 4.0, 1.0e5)
            yield f"{kind} {n} on a podium", Podium(b, 4, 1.5, 0.3, 2.5e4, 1.0e6)


@pytest.mark.parametrize("name,system", list(_systems()), ids=[n for n, _ in _systems()])
def test_the_rocking_phase_is_balanced_as_lapack_does(name, system):
    for modes in sorted({1, 2, system.building.stories}):
        A = HybridSystem(system, modes).A[ROCK]
        B, d = balance_scaling(A)
        B_ref, (d_ref, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
        np.testing.assert_array_equal(d, d_ref)          # powers of 2: the same choice, exactly
        np.testing.assert_array_equal(B, B_ref)
        np.testing.assert_array_equal(B, A / d[:, None] * d[None, :])
        assert np.all(np.log2(d) == np.round(np.log2(d)))


def test_balancing_leaves_a_balanced_matrix_alone_and_rejects_non_finite_entries():
    A = np.array([[1.0, 2.0], [3.0, 4.0]])
    B, d = balance_scaling(A)
    np.testing.assert_array_equal(d, [1.0, 1.0])
    np.testing.assert_array_equal(B, A)
    assert B is not A
    skewed = np.array([[0.0, 1.0e6], [1.0e-6, 0.0]])
    B, d = balance_scaling(skewed)
    B_ref, (d_ref, _) = scipy.linalg.matrix_balance(skewed, permute=False, separate=True)
    np.testing.assert_array_equal(d, d_ref)
    np.testing.assert_array_equal(B, B_ref)
    with pytest.raises(ValueError, match="non-finite"):
        balance_scaling(np.array([[1.0, np.nan], [0.0, 1.0]]))


@pytest.mark.parametrize("name,system", list(_systems()), ids=[n for n, _ in _systems()])
def test_the_compiled_balancing_sweeps_are_the_python_ones_bit_for_bit(name, system, monkeypatch):
    """balance_scaling runs its sweeps compiled where numba is loaded and as Python on lists
    of floats where it is not (one function: rockflex.model.gebal compiles
    balance_loop.balance_sweeps): the two must give the same bits, and both scipy's."""
    import sys

    import rockflex.model.gebal  # noqa: F401  (numba loaded: the compiled path)
    from rockflex.model import linalg
    for modes in sorted({1, system.building.stories}):
        A = HybridSystem(system, modes).A[ROCK]
        assert "numba" in sys.modules
        B, d = linalg.balance_scaling(A)
        with monkeypatch.context() as m:
            m.delitem(sys.modules, "numba")            # as in a process that has not loaded it
            B_py, d_py = linalg.balance_scaling(A)
        np.testing.assert_array_equal(B_py, B)
        np.testing.assert_array_equal(d_py, d)
        B_ref, (d_ref, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
        np.testing.assert_array_equal(d_py, d_ref)
        np.testing.assert_array_equal(B_py, B_ref)
