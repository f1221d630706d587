"""The typed records the kernel takes and returns: namedtuples of arrays and floats.

- :class:`~rockflex.model.hybrid.Phases` (from the model): both phases in their eigenbasis;
- :class:`Contact`: the floats of the guards and of the impact resets;
- :class:`Inertia`: the rocking-phase M, the damping and the VVEL lever;
- :class:`Step`: the coefficients of one nominal step and of the energy quadrature;
- :class:`Buffers`: everything a run writes — the time series, the :class:`Events`, the
  final state, peaks, counts and work, and its :class:`Workspace`;
- :class:`PhaseView` of :class:`Propagator`, :class:`NominalView`, :class:`EnergyView`:
  the live part of one phase, taken inside the kernel at a phase change (what advancing
  it and its guards, the fast path and the energy balance read);
- :class:`Mode`: the discrete state the loop carries (phase, pivot, flags);
- :class:`Outcome`: what :func:`~rockflex.engine.kernel.run` returns.

numba compiles a namedtuple into a struct of its fields. The caller allocates every
array (:func:`empty_buffers`, scratch space included) and holds it for the duration of the
run, so the kernel allocates nothing and runs without numba's runtime (no reference counts;
:func:`~rockflex.engine.kernel.run`). The small arrays of :class:`Buffers` are indexed by
the named constants below.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..model.hybrid import HybridSystem, Phases

__all__ = ["Phases", "Contact", "Inertia", "Step", "Events", "Workspace", "Buffers", "Propagator",
           "NominalView", "EnergyView", "PhaseView", "Mode", "Outcome", "contact_record", "inertia_record",
           "dense_size", "STEP_BLOCK", "TAYLOR_MAX", "new_workspace", "empty_buffers", "PEAK_THETA",
           "PEAK_ROOF", "PEAK_SHEAR", "COUNT_UPLIFTS", "COUNT_IMPACTS", "COUNT_GENERAL", "WORK_INPUT",
           "WORK_DAMPING", "WORK_GROSS", "WORK_IMPACT_LOSS"]

# Buffers.peaks: maxima of |θ| [rad], |u_N| [m], |V_b| [N] over the samples and the event instants;
# the least s·θ̈ [rad/s²] over the rocking samples and events (0: at rest the contacts carry the
# weight) and the first time [s] it fell below Contact.lift_accel (a contact lifted off), or −1
PEAK_THETA, PEAK_ROOF, PEAK_SHEAR, PEAK_REACTION, PEAK_LIFT_OFF_TIME = 0, 1, 2, 3, 4
# Buffers.counts: uplifts, impacts, and (sub)steps that took the general path
COUNT_UPLIFTS, COUNT_IMPACTS, COUNT_GENERAL = 0, 1, 2
# Buffers.work [J]: ∫ input power dt, ∫ damping power dt, ∫ |input power| dt (the scale of the
# energy balance), kinetic energy lost at impacts
WORK_INPUT, WORK_DAMPING, WORK_GROSS, WORK_IMPACT_LOSS = 0, 1, 2, 3


class Contact(NamedTuple):
    """The numbers of the guards and of the impact resets (SI units)."""

    mo_ground: float         # the ü_g term of M_o [N·m per m/s²]
    m_r: float               # resisting moment M_r [N·m] (uplift at |M_o| > M_r)
    theta_bound: float       # |θ| [rad] at which the overturn guard stops the run (θ_ov under
    #                          the threshold rule, beyond it under the free-motion rule)
    lift_accel: float        # the s·θ̈ [rad/s²] below which a contact lifts off (model.contact)
    modes: int               # k retained modes: x = [θ, q_1…q_k, θ̇, q̇_1…q̇_k]
    impact: int              # the ImpactRule (VVEL or RESTITUTION)
    restitution: float       # r of the podium's impact (Eq 21)
    rest_velocity: float     # a podium rests after an impact leaving |θ̇| below this [rad/s]
    rest_amplitude: float    # ... or whose rebound would rise less than this [rad]


class Inertia(NamedTuple):
    """The rocking-phase matrices that the resets and the energy balance read."""

    mass: np.ndarray         # (k+1, k+1) M: the kinetic energy lost at impacts
    damping: np.ndarray      # (k+1,) the diagonal of C: the damping power
    lever: np.ndarray        # (k,) VVEL: q̇ += lever θ̇ (Eq 18)


class Step(NamedTuple):
    """One nominal step of length ``h`` in each phase, precomputed
    (:func:`~rockflex.engine.coefficients.nominal_step`): ``y ← E y + C0 u_0 + C1 u_1 + s CC``;
    the step's input and damping work as quadratic forms of ``z = [Re y_1, Im y_1, …, u_0, u_1, s]``
    (:func:`~rockflex.engine.coefficients.work_forms`; empty without energy); each phase's
    fastest rate, which picks the general path's rule for a (sub)step's work, and the Taylor
    rows of that work (:func:`~rockflex.engine.coefficients.taylor_rows`; empty without
    energy)."""

    h: float                 # nominal step [s]
    E: np.ndarray            # (2, m) complex
    C0: np.ndarray           # (2, m) complex
    C1: np.ndarray           # (2, m) complex
    CC: np.ndarray           # (2, m) complex
    accel: np.ndarray        # (2, m) complex: θ̈ = Re(accel·y) + accel_ground ü_g + s accel_pivot
    accel_ground: np.ndarray  # (2,) (coefficients.theta_acceleration; zero in a dense phase)
    accel_pivot: np.ndarray  # (2,)
    hold: np.ndarray         # (2, 2, 2m+3): the input work is u_0 hold[p, 0]·z + u_1 hold[p, 1]·z
    damping: np.ndarray      # (2, 2m+3, 2m+3): the symmetric damping form Q (the work zᵀ Q z)
    coupled: np.ndarray      # (2,) int64: 1 where Q couples the coordinates, 0 where it is 2×2-diagonal
    lam_max: np.ndarray      # (2,) the largest |λ| of each phase (the general path's quadrature rule)
    taylor: np.ndarray       # (2, 2m+3, (TAYLOR_MAX+1)(k+1)): the Taylor rows of the general path's work


class Events(NamedTuple):
    """The event record of a run, with room for ``cap`` events."""

    time: np.ndarray         # (cap,) [s]
    kind: np.ndarray         # (cap,) int64: EventKind
    pivot: np.ndarray        # (cap,) the pivot s at the event (0 for rest)
    state: np.ndarray        # (cap, n) the state x at each event when the series is kept, else (1, n)


STEP_BLOCK = 64
"""Nominal steps whose work :func:`~rockflex.engine.energy.block_work` takes at once (the
columns of the workspace's ``block_z``): every step's forms are the same arithmetic on other
numbers, so the compiler runs them across the block in vector lanes, each step's in the
order of one step alone — where one step's forms were scalar: without reassociation no sum
over a step's coordinates can be vectorized."""

TAYLOR_MAX = 19
"""The highest power of t in a (sub)step's Taylor polynomial of the exact solution
(:func:`~rockflex.engine.energy.taylor_work`), for |λτ| up to 1, where it is exact to
1e-17 of its terms."""


class Workspace(NamedTuple):
    """Scratch coordinates of the loop, (m,) complex each (the float arrays aside)."""

    y: np.ndarray            # the state in the current phase's eigenbasis
    ynew: np.ndarray         # ... at the end of the (sub)step or at its event
    work: np.ndarray         # scratch of the guard evaluations
    zero: np.ndarray         # zeros: the rest phase's pivot weights γ
    flat: np.ndarray         # (2m,) float: y read as [Re y_1, Im y_1, …] (the same memory)
    flat_new: np.ndarray     # (2m,) float: ynew read the same way (the same memory)
    form: np.ndarray         # (2m,) float: scratch of the energy balance (the velocities at a quadrature
    #                          node, an impact's velocities before it)
    block_z: np.ndarray      # (2m, STEP_BLOCK) float: the nominal steps' states (flat) whose work is due
    block_u: np.ndarray      # (3, STEP_BLOCK) float: ... and their u_0, u_1 and pivot s
    block_forms: np.ndarray  # (3 + 2m, STEP_BLOCK) float: scratch of their work forms (the block is
    #                          allocated with energy off too: 8·64·(6 + 4m) bytes)
    node: np.ndarray         # the state at a quadrature node
    taylor: np.ndarray       # (2, (TAYLOR_MAX+2)(k+1)) float: scratch of a (sub)step's Taylor work
    dense: np.ndarray        # (3, N, N) float: scratch of a dense phase's exponential (N its Z's size, or 0)


class Buffers(NamedTuple):
    """Everything a run writes. ``series`` (samples, m) the coordinates y and
    ``series_pivot`` (samples,) the pivot at each sample when ``store`` ((1, m), (1,)
    otherwise)."""

    store: bool              # keep the time series
    energy: bool             # integrate the energy balance
    series: np.ndarray       # (samples, m) complex
    series_pivot: np.ndarray # (samples,) s (0 at rest)
    events: Events
    state: np.ndarray        # (n,) the real state x: at the last event, and at the end
    peaks: np.ndarray        # (5,) PEAK_*
    counts: np.ndarray       # (3,) int64, COUNT_*
    work: np.ndarray         # (4,) WORK_* [J]
    workspace: Workspace     # its y is the state the run starts from (zeros: from rest) ...
    start_pivot: float       # ... in the phase of this pivot (0: at rest; ±1: rocking, a continued run)


class Propagator(NamedTuple):
    """The live entries (the first ``m' = sizes[p]``) of one phase's arrays that advancing
    it reads (:func:`~rockflex.engine.propagation.advance`); its output rows go beside it."""

    lam: np.ndarray          # (m',) eigenvalues
    beta: np.ndarray         # (m',) ü_g weights
    gam: np.ndarray          # (m',) pivot weights (zero at rest)
    Z: np.ndarray            # augmented matrix of a dense phase, or (0, 0)
    scratch: np.ndarray      # (3, N, N) the workspace of its exponential (Workspace.dense)


class NominalView(NamedTuple):
    """The same phase's nominal step, ``y ← E y + C0 u_0 + C1 u_1 + s CC``, and the rate of
    M_o at rest (what the fast path reads)."""

    E: np.ndarray            # (m',)
    C0: np.ndarray
    C1: np.ndarray
    CC: np.ndarray
    accel: np.ndarray        # (m',) θ̈ = Re(accel·y) + accel_ground ü_g + s accel_pivot
    accel_ground: float
    accel_pivot: float
    mo_rate: np.ndarray      # (m',) the M_o rate row of the rest phase
    mo_rate_beta: float      # its ü_g weight


class EnergyView(NamedTuple):
    """The same phase's work forms of the nominal step (what the energy balance reads, with
    the phase's V)."""

    hold: np.ndarray         # (2, 2m+3) the input-work rows
    damping: np.ndarray      # (2m+3, 2m+3) the damping form
    coupled: int             # it couples the coordinates (else 2×2-diagonal)
    lam_max: float           # the phase's largest |λ|
    taylor: np.ndarray       # (2m+3, (TAYLOR_MAX+1)(k+1)) the Taylor rows of a (sub)step's work


class PhaseView(NamedTuple):
    """Everything the loop reads of the current phase (views of the caller's arrays, taken at a
    phase change)."""

    V: np.ndarray            # (m, 2, n) V by column (Phases.V_columns): x = Re(V y)
    rows: np.ndarray         # (6, m') output rows (OutputRow)
    prop: Propagator
    nominal: NominalView
    energy: EnergyView
    m: int                   # m' = sizes[p], the live coordinates
    fastable: bool           # not dense: a nominal step may take the fast path
    ground: np.ndarray       # (6,) the output rows' ü_g terms (Phases.out_ground)
    pivot: np.ndarray        # (6,) their pivot terms (Phases.out_pivot)


class Mode(NamedTuple):
    """The discrete state of the hybrid system, carried by the loop (scalars only)."""

    phase: int               # Phase: REST or ROCK
    pivot: float             # s: +1 about the right pivot, −1 the left one, 0 at rest
    fresh: bool              # the rocking phase started at θ = 0 at the current instant ...
    lifted: bool             # ... by an uplift (θ̇ = 0), so it may be a graze
    armed: bool              # the uplift guards are armed (disarmed after a graze)


class Outcome(NamedTuple):
    """What a run returns; the rest of its results are in its :class:`Buffers`."""

    status: int              # Status: OK, or EVENTS_FULL (run again with more room for events)
    n_events: int            # events recorded
    n_samples: int           # samples done (all of the record's, unless it overturned)
    overturned: bool
    pivot: float             # the pivot s at the end (0: at rest), the phase of workspace.y


def contact_record(hs: HybridSystem, theta_bound: float | None = None,
                   lift_accel: float = -np.inf) -> Contact:
    """The :class:`Contact` record of a :class:`~rockflex.model.hybrid.HybridSystem`; the
    overturn guard at ``theta_bound`` (default θ_ov), lift-off below ``lift_accel``."""
    bound = hs.overturning_angle if theta_bound is None else float(theta_bound)
    return Contact(float(hs.mo_ground), hs.resisting_moment, bound, float(lift_accel), hs.modes,
                   int(hs.impact), hs.restitution, float(hs.rest_velocity), hs.rest_amplitude)


def inertia_record(hs: HybridSystem) -> Inertia:
    """The :class:`Inertia` record of a :class:`~rockflex.model.hybrid.HybridSystem`."""
    return Inertia(*(np.ascontiguousarray(a) for a in (hs.M, hs.damping_diag, hs.lever)))


def dense_size(phases: Phases) -> int:
    """The size of the augmented matrix of a dense phase of ``phases`` (0: none is dense)."""
    return max(phases.Z_rest.shape[0], phases.Z_rock.shape[0])


def new_workspace(m: int, n: int, dense: int = 0, y: np.ndarray | None = None) -> Workspace:
    """A zeroed :class:`Workspace` of ``m`` coordinates and state size ``n`` (and a dense
    phase's scratch of size ``dense``), its state ``y`` the given one if any; ``flat`` and
    ``flat_new`` read y and ynew."""
    y = np.zeros(m, complex) if y is None else y
    ynew, work, zero = (np.zeros(m, complex) for _ in range(3))
    return Workspace(y, ynew, work, zero, y.view(np.float64), ynew.view(np.float64), np.zeros(2 * m),
                     np.zeros((2 * m, STEP_BLOCK)), np.zeros((3, STEP_BLOCK)),
                     np.zeros((3 + 2 * m, STEP_BLOCK)),
                     np.zeros(m, complex), np.zeros((2, (TAYLOR_MAX + 2) * (n // 2))),
                     np.zeros((3, dense, dense)))


def empty_buffers(samples: int, m: int, n: int, cap: int, store: bool, energy: bool,
                  dense: int = 0) -> Buffers:
    """Zeroed :class:`Buffers` for a record of ``samples`` samples, ``m`` coordinates, state
    size ``n``, room for ``cap`` events and the exponential of a dense phase's augmented
    matrix of size ``dense`` (0: none is dense)."""
    events = Events(np.zeros(cap), np.zeros(cap, np.int64), np.zeros(cap), np.zeros((cap if store else 1, n)))
    workspace = new_workspace(m, n, dense)
    kept = samples if store else 1
    return Buffers(store, energy, np.zeros((kept, m), complex), np.zeros(kept), events, np.zeros(n),
                   np.array([0.0, 0.0, 0.0, 0.0, -1.0]), np.zeros(3, np.int64), np.zeros(4), workspace, 0.0)
