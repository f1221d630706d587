"""The coefficients of the nominal step (numpy, once per system and step length): the
exact first-order hold of every phase over one step, and the energy quadrature's nodes."""
from __future__ import annotations

import numpy as np

from ..model.first_order_hold import propagation_coefficients
from ..model.hybrid import ROCK

__all__ = ["GAUSS_NODES", "GAUSS_WEIGHTS", "ENERGY_PANEL_ANGLE", "nominal_step", "step_coefficients"]

GAUSS_NODES = np.array([-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526])
GAUSS_WEIGHTS = np.array([0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538])

ENERGY_PANEL_ANGLE = 0.5
"""Largest |λ|·(panel width) of the energy quadrature."""


def nominal_step(lam, beta, gam, h, energy=True):
    """``E, C0, C1, CC`` (2, n) for one step of length h in each phase, and the energy
    quadrature nodes ``EN, A0, A1, AC`` (2, G, n), ``GT`` (G,), ``GW`` (G,) (G = 0
    without ``energy``: a run that does not balance energy never reads them)."""
    n = lam.shape[1]
    E = np.zeros((2, n), complex)
    C0, C1, CC = np.zeros_like(E), np.zeros_like(E), np.zeros_like(E)
    lam_max = np.abs(lam).max()
    panels = int(lam_max * h / ENERGY_PANEL_ANGLE) + 1 if energy else 0
    width = h / max(panels, 1)
    GT = (np.arange(panels)[:, None] * width + 0.5 * width * (1.0 + GAUSS_NODES[None, :])).ravel()
    GW = np.tile(0.5 * width * GAUSS_WEIGHTS, panels)
    EN = np.zeros((2, GT.size, n), complex)
    A0n, A1n, ACn = np.zeros_like(EN), np.zeros_like(EN), np.zeros_like(EN)
    for p in range(2):
        e, a0, a1, ac = propagation_coefficients(lam[p], beta[p], gam[p], [h], h)
        E[p], C0[p], C1[p], CC[p] = e[0], a0[0], a1[0], ac[0]
        if energy:
            EN[p], A0n[p], A1n[p], ACn[p] = propagation_coefficients(lam[p], beta[p], gam[p], GT, h)
    return E, C0, C1, CC, EN, A0n, A1n, ACn, GT, GW


def step_coefficients(hs, h: float, energy: bool = True):
    """:func:`nominal_step` of a :class:`~rockflex.model.hybrid.HybridSystem` for a step of
    length h [s], with the energy quadrature nodes if ``energy``; cached on the system
    (``hs.step_cache``) per h."""
    cache = hs.step_cache
    if (h, True) in cache:
        return cache[(h, True)]
    if (h, energy) not in cache:
        lam, _, _, beta, gam_rock, *_ = hs.kernel_arrays()
        gam = np.zeros_like(beta)
        gam[ROCK] = gam_rock
        cache[(h, energy)] = nominal_step(lam, beta, gam, h, energy)
    return cache[(h, energy)]
