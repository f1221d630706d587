"""The typed records the kernel takes and returns: namedtuples of arrays and floats.

numba compiles a namedtuple into a struct of its fields and gives its arrays one name
each. A compiled function increfs every array of its arguments on entry (an atomic
operation each): the records that are passed on in the loop are small, and each holds
only what its readers read.

- :class:`~rockflex.model.hybrid.Phases` (from the model): both phases in their eigenbasis;
- :class:`Contact`: the floats of the guards and the impact resets;
- :class:`Inertia`: the rocking-phase M, the damping and the VVEL lever;
- :class:`Step`: the coefficients of one nominal step and the energy quadrature;
- :class:`Buffers`: what a run fills (time series, :class:`Events`) and whether it balances energy;
- :class:`Propagator`, :class:`NominalView`, :class:`EnergyView`: the live part of one
  phase, taken inside the kernel at a phase change (what the guards, the fast path and
  the energy balance read);
- :class:`Outcome`: what :func:`~rockflex.engine.kernel.run` returns.

The kernel's small accumulator arrays are indexed by the named constants below.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..model.hybrid import HybridSystem, Phases

__all__ = ["Phases", "Contact", "Inertia", "Step", "Events", "Buffers", "Propagator", "NominalView", "EnergyView", "Outcome",
           "contact_record", "inertia_record",
           "empty_buffers", "PEAK_THETA", "PEAK_ROOF", "PEAK_SHEAR", "COUNT_UPLIFTS", "COUNT_IMPACTS",
           "COUNT_GENERAL", "WORK_INPUT", "WORK_DAMPING", "WORK_GROSS", "WORK_IMPACT_LOSS"]

# Outcome.peaks: maxima of |θ|, |u_N|, |V_b| over the samples and the event instants
PEAK_THETA, PEAK_ROOF, PEAK_SHEAR = 0, 1, 2
# Outcome.counts: uplifts, impacts, and (sub)steps that took the general path
COUNT_UPLIFTS, COUNT_IMPACTS, COUNT_GENERAL = 0, 1, 2
# the kernel's work accumulators [J]: ∫ input power, ∫ damping power, ∫ |input power|, impact losses
WORK_INPUT, WORK_DAMPING, WORK_GROSS, WORK_IMPACT_LOSS = 0, 1, 2, 3


class Contact(NamedTuple):
    """The numbers of the guards and of the impact resets (SI units; floats only, so a
    record that costs no reference counting where the guards pass it on)."""

    mo_ground: float         # the ü_g term of M_o [N·m per m/s²]
    m_r: float               # resisting moment M_r [N·m] (uplift at |M_o| > M_r)
    theta_ov: float          # overturning angle θ_ov [rad]
    modes: int               # k retained modes: x = [θ, q_1…q_k, θ̇, q̇_1…q̇_k]
    impact: int              # the ImpactRule (VVEL or RESTITUTION)
    restitution: float       # r of the podium's impact (Eq 21)
    rest_velocity: float     # a podium rests after an impact leaving |θ̇| below this [rad/s]
    rest_amplitude: float    # ... or whose rebound would rise less than this [rad]


class Inertia(NamedTuple):
    """The rocking-phase matrices the resets and the energy balance read."""

    mass: np.ndarray         # (k+1, k+1) M: the kinetic energy lost at impacts
    damping: np.ndarray      # (k+1,) the diagonal of C: the damping power
    lever: np.ndarray        # (k,) VVEL: q̇ += lever θ̇ (Eq 18)


class Step(NamedTuple):
    """One nominal step of length ``h`` in each phase, precomputed
    (:func:`~rockflex.engine.coefficients.nominal_step`): ``y ← E y + C0 u_0 + C1 u_1 + s CC``;
    the same to the G energy quadrature nodes of the step; and the Gauss rule of the
    general path's energy quadrature."""

    h: float                 # nominal step [s]
    E: np.ndarray            # (2, m) complex
    C0: np.ndarray           # (2, m) complex
    C1: np.ndarray           # (2, m) complex
    CC: np.ndarray           # (2, m) complex
    EN: np.ndarray           # (2, G, m) complex: E to the quadrature nodes (G = 0 without energy)
    A0: np.ndarray           # (2, G, m) complex
    A1: np.ndarray           # (2, G, m) complex
    AC: np.ndarray           # (2, G, m) complex
    GT: np.ndarray           # (G,) node times in the step [s]
    GW: np.ndarray           # (G,) node weights [s]
    nodes: np.ndarray        # (4,) Gauss–Legendre nodes on [−1, 1]
    weights: np.ndarray      # (4,) their weights


class Events(NamedTuple):
    """The event record of a run: room for ``cap`` events."""

    time: np.ndarray         # (cap,) [s]
    kind: np.ndarray         # (cap,) int64: EventKind
    pivot: np.ndarray        # (cap,) float: the pivot s at the event (0 for rest)
    state: np.ndarray        # (cap, n) the state x at each event when the series is kept, else (1, n)


class Buffers(NamedTuple):
    """What a run fills: the time series (``series`` (samples, m), the coordinates y, and
    ``series_pivot`` (samples,), the pivot at each sample, when ``store``; (1, m), (1,)
    otherwise) and the :class:`Events`."""

    store: bool              # keep the time series
    energy: bool             # integrate the energy balance
    series: np.ndarray       # (samples, m) complex
    series_pivot: np.ndarray # (samples,) float: s (0 at rest)
    events: Events


class Propagator(NamedTuple):
    """The live entries (the first ``sizes[p]``) of one phase's arrays that advancing it
    reads (:func:`~rockflex.engine.propagation.advance`); its output rows go beside it."""

    lam: np.ndarray          # (m',) eigenvalues
    beta: np.ndarray         # (m',) ü_g weights
    gam: np.ndarray          # (m',) pivot weights (zero at rest)
    Z: np.ndarray            # augmented matrix of a dense phase, or (0, 0)


class NominalView(NamedTuple):
    """The same phase's nominal step, ``y ← E y + C0 u_0 + C1 u_1 + s CC``, and the rate of
    M_o at rest (what the fast path reads)."""

    E: np.ndarray            # (m',)
    C0: np.ndarray
    C1: np.ndarray
    CC: np.ndarray
    mo_rate: np.ndarray      # (m',) the M_o rate row of the rest phase
    mo_rate_beta: float      # its ü_g weight


class EnergyView(NamedTuple):
    """The same phase's nominal step to the energy nodes and its velocity rows (what the
    energy balance reads)."""

    EN: np.ndarray           # (G, m')
    A0: np.ndarray
    A1: np.ndarray
    AC: np.ndarray
    Vvel: np.ndarray         # (k+1, m') velocity rows of V (ż = Re(Vvel y))


class Outcome(NamedTuple):
    """What a run returns."""

    status: int              # Status (OK, EVENTS_FULL)
    n_events: int            # events recorded
    n_samples: int           # samples done (the record's, unless it overturned)
    peaks: np.ndarray        # (3,) PEAK_THETA [rad], PEAK_ROOF [m], PEAK_SHEAR [N]
    counts: np.ndarray       # (3,) int64: COUNT_UPLIFTS, COUNT_IMPACTS, COUNT_GENERAL
    overturned: bool
    input_work: float        # ∫ P_in dt [J]
    damping_work: float      # ∫ ż·C ż dt [J]
    impact_loss: float       # kinetic energy lost at impacts [J]
    gross_input_work: float  # ∫ |P_in| dt [J], the scale of the energy balance
    x: np.ndarray            # (n,) the final state


def contact_record(hs: HybridSystem) -> Contact:
    """The :class:`Contact` record of a :class:`~rockflex.model.hybrid.HybridSystem`."""
    return Contact(float(hs.mo_ground), hs.resisting_moment, hs.overturning_angle, hs.modes, int(hs.impact),
                   hs.restitution, float(hs.rest_velocity), hs.rest_amplitude)


def inertia_record(hs: HybridSystem) -> Inertia:
    """The :class:`Inertia` record of a :class:`~rockflex.model.hybrid.HybridSystem`."""
    return Inertia(hs.M, hs.damping_diag, hs.lever)


def empty_buffers(samples: int, m: int, n: int, cap: int, store: bool, energy: bool) -> Buffers:
    """Zeroed :class:`Buffers` for a record of ``samples`` samples, ``m`` coordinates, state
    size ``n`` and room for ``cap`` events."""
    events = Events(np.zeros(cap), np.zeros(cap, np.int64), np.zeros(cap), np.zeros((cap if store else 1, n)))
    return Buffers(store, energy, np.zeros((samples if store else 1, m), complex), np.zeros(samples if store else 1),
                   events)
