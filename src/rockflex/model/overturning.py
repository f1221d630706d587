"""When a run has overturned: the rule, its bound, and the free motion's verdict.

Two rules (``overturning=``):

* ``"free-motion"`` (default), as the linear theory decides it (Zhang & Makris 2001,
  J. Eng. Mech. 127(5)): passing θ_ov while the ground moves is not overturning. The run
  goes on past θ_ov, zero ground acceleration is appended after the record (a tail) as
  long as the free motion is undecided, and the run has overturned when |θ| reaches
  :data:`BOUND_FACTOR`·θ_ov (beyond which the linearized equations mean nothing,
  ``docs/physics.md``) or when, in a free rocking phase, the unstable eigen-coordinate
  of the deviation from the unstable equilibrium carries |θ| away for certain.
* ``"threshold"``: the run stops the first time |θ| = θ_ov (conservative; no tail).

Free rocking (no input) about pivot s is ``ẋ = A x + s b_r``; in the eigenbasis ``y = W x``
each coordinate is ``y_i(t) = −sγ_i/λ_i + d_i e^{λ_i t}`` with ``d_i = y_i + sγ_i/λ_i`` the
deviation from the equilibrium. One eigenvalue λ_u is real and positive; the others have
Re λ ≤ 0. Then ``sθ(t) ≥ sθ_eq + s c_u e^{λ_u t} − Σ_{i≠u} |o_i d_i|`` (``o`` the θ row,
``c_u = Re(o_u d_u)``): when ``s c_u > 0`` and ``sθ_eq + s c_u > Σ_{i≠u} |o_i d_i|`` θ can
never come back to zero and grows without bound — overturned. At rest (no input), every
coordinate decays, so ``|M_o(t)| ≤ Σ |r_i y_i|`` for all later t: below M_r the building
never lifts again. And on a foundation the energy never rises without input: below the
pass level of :func:`pass_level` |θ| never reaches the pass — safe.
"""
from __future__ import annotations

import math
import weakref

import numpy as np

from ..errors import InputError
from .hybrid import OUT_MO, REST, ROCK, VVEL, HybridSystem

RULES = ("free-motion", "threshold")
"""The overturning rules; the first is the default."""

DEFAULT_RULE = RULES[0]

BOUND_FACTOR = 3.0
"""The free-motion rule's overturn bound in units of θ_ov: at |θ| = 3θ_ov the block has
turned twice as far past its unstable equilibrium as that lies from rest, and bringing
it back would take a ground acceleration above 3 g·θ_ov (three times the uplift level)
held against a motion that grows as e^{pt}; there θ is also beyond the range in which
sin θ ≈ θ holds for all but the squattest bases (docs/physics.md, "Validity domain")."""

TAIL_FIRST = 5.0
"""The first tail of zero input [s] (at least; or 5/p when the rocking is slower)."""

TAIL_DOUBLINGS = 6
"""The tail doubles until the free motion is decided, at most this many times (5 s → 320 s)."""

# verdicts of the free motion at the end of a run
SAFE, OVERTURNS, UNDECIDED = "safe", "overturns", "undecided"


def check_rule(rule) -> str:
    """The rule, checked (InputError naming ``overturning``)."""
    if rule not in RULES:
        raise InputError("overturning", f"unknown rule {rule!r} (free-motion or threshold)")
    return rule


def bound(hs: HybridSystem, rule: str) -> float:
    """The |θ| [rad] at which the overturn guard stops a run under ``rule``."""
    return hs.overturning_angle * (1.0 if check_rule(rule) == "threshold" else BOUND_FACTOR)


def first_tail(hs: HybridSystem) -> float:
    """Length [s] of the first tail of zero input: :data:`TAIL_FIRST` or 5/p."""
    return max(TAIL_FIRST, 5.0 / math.sqrt(-hs.system.p2))


_PASS_LEVELS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()   # HybridSystem → pass_level


def pass_level(hs: HybridSystem) -> tuple[float, float]:
    """The mountain pass of the free motion: ``(E*, θ*)`` [J, rad]. Minimized over the
    flexible coordinates, the potential ``½ zᵀKz + M_r|θ|`` is ``M_r|θ| − ½K_eff θ²``
    (``K_eff`` the Schur complement of the flexible block, > 0); its maximum ``E* =
    M_r²/(2K_eff)`` at ``θ* = M_r/K_eff`` is the least energy with which |θ| can pass θ*."""
    if hs not in _PASS_LEVELS:        # once per system: a sweep asks it after every run
        K = hs.K
        k_eff = -(K[0, 0] - K[0, 1:] @ np.linalg.solve(K[1:, 1:], K[1:, 0])) if K.shape[0] > 1 else -K[0, 0]
        _PASS_LEVELS[hs] = (hs.resisting_moment**2 / (2.0 * k_eff), hs.resisting_moment / k_eff)
    return _PASS_LEVELS[hs]


def free_motion(hs: HybridSystem, x: np.ndarray) -> tuple[str, int]:
    """The verdict of the free motion (zero input) from the real state ``x`` (2(k+1),) at
    the end of a run: ``(SAFE | OVERTURNS | UNDECIDED, sign)``.

    SAFE: on a foundation, the energy (never rising without input: damping and VVEL
    impacts only take) is below the pass level :func:`pass_level` with |θ| < θ*, so |θ|
    never reaches θ* (not used on a podium, whose impacts can add a little kinetic
    energy through the superstructure's cross term); or the
    building is at rest and ``Σ|r_i y_i| < M_r`` (it never lifts again). OVERTURNS: in a
    rocking phase the unstable coordinate carries |θ| away for certain (module docstring).
    ``sign`` is ``sign(s c_u)`` in a rocking phase (+1: away from θ = 0), 0 at rest. Rocking
    is told from rest by θ ≠ 0 (at rest θ is exactly 0)."""
    if hs.impact == VVEL:             # a podium impact can add a little energy (docs/physics.md)
        e_pass, theta_pass = pass_level(hs)
        if abs(x[0]) < theta_pass and hs.kinetic_energy(x) + hs.potential_energy(x) < e_pass:
            return SAFE, 0
    lam, V, W, _ = hs.eigen()
    if x[0] == 0.0:
        y = W[REST] @ x
        r = hs.outputs[REST, OUT_MO] @ V[REST]
        return (SAFE if np.abs(r * y).sum() < hs.resisting_moment else UNDECIDED), 0
    s = math.copysign(1.0, x[0])
    y = W[ROCK] @ x
    gam = W[ROCK] @ hs.b_rock
    lr = lam[ROCK]
    eq = -s * gam / lr                       # the unstable equilibrium, in the eigenbasis
    d = y - eq
    o = V[ROCK][0]                           # θ = Re(o · y)
    u = int(np.argmax(lr.real))
    c_u = float((o[u] * d[u]).real)
    theta_eq = float((o @ eq).real)
    stable = float(np.abs(np.delete(o * d, u)).sum())
    sign = 1 if s * c_u > 0.0 else -1
    if sign > 0 and s * theta_eq + s * c_u > stable:
        return OVERTURNS, sign
    return UNDECIDED, sign


SURE_MARGIN = 1e-9
"""Relative margin of :func:`surely_safe` below the levels of :func:`free_motion`'s SAFE tests."""


def surely_safe(hs: HybridSystem, states: np.ndarray) -> np.ndarray:
    """(R,) bool over the rows of ``states`` (R, 2(k+1)): the free motion is SAFE by
    :func:`free_motion`'s own tests, passed with a relative margin :data:`SURE_MARGIN` —
    the same tests on many end states at once (a sweep's batch), so that a True here is a
    SAFE there whatever the round-off of the matrix products; a False only means "ask
    :func:`free_motion`"."""
    states = np.atleast_2d(states)
    k, keep = hs.modes, 1.0 - SURE_MARGIN
    theta = states[:, 0]
    safe = np.zeros(states.shape[0], bool)
    if hs.impact == VVEL:
        e_pass, theta_pass = pass_level(hs)
        z, zd = states[:, :k + 1], states[:, k + 1:]
        energy = 0.5 * np.einsum("ri,ij,rj->r", zd, hs.M, zd) + 0.5 * np.einsum("ri,ij,rj->r", z, hs.K, z) \
            + hs.resisting_moment * np.abs(theta)
        safe |= (np.abs(theta) < keep * theta_pass) & (energy < keep * e_pass)
    at_rest = theta == 0.0
    if at_rest.any():
        _, V, W, _ = hs.eigen()
        r = hs.outputs[REST, OUT_MO] @ V[REST]
        bound = np.abs((states[at_rest] @ W[REST].T) * r).sum(axis=1)
        safe[at_rest] |= bound < keep * hs.resisting_moment
    return safe
