"""The coefficients of the nominal step (numpy, once per system and step length).

Most steps of a record have its nominal length ``h``; their exact first-order-hold
coefficients (:func:`~rockflex.model.first_order_hold.propagation_coefficients`) are the
same in every step, so the kernel's fast path advances them as ``y ← E y + C0 u_0 + C1 u_1
+ s CC`` and integrates the energy at Gauss nodes whose coefficients are precomputed too.
"""
from __future__ import annotations

import numpy as np

from ..model.first_order_hold import propagation_coefficients
from ..model.hybrid import ROCK, Phases
from .records import Step

__all__ = ["GAUSS_NODES", "GAUSS_WEIGHTS", "ENERGY_PANEL_ANGLE", "nominal_step"]

GAUSS_NODES = np.array([-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526])
"""4-point Gauss–Legendre nodes on [−1, 1] (the energy quadrature)."""
GAUSS_WEIGHTS = np.array([0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538])
"""Their weights."""

ENERGY_PANEL_ANGLE = 0.5
"""Largest |λ|·(panel width) of the energy quadrature."""


def nominal_step(phases: Phases, h: float, energy: bool = True) -> Step:
    """The :class:`~rockflex.engine.records.Step` of one step of length h [s] in each
    phase: ``E, C0, C1, CC`` (2, m), and the energy quadrature nodes ``EN, A0, A1, AC``
    (2, G, m), ``GT`` (G,), ``GW`` (G,) (G = 0 without ``energy``: a run that does not
    balance energy never reads them)."""
    lam, beta = phases.lam, phases.beta
    gam = np.zeros_like(beta)
    gam[ROCK] = phases.gam_rock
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
    return Step(float(h), E, C0, C1, CC, EN, A0n, A1n, ACn, GT, GW, GAUSS_NODES, GAUSS_WEIGHTS)
