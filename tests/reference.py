"""Independent reference integrator for rockflex's test suite.

This module integrates the equations of motion of a building on a rocking foundation or
a rocking podium directly in physical coordinates, with a general-purpose ODE solver
(``scipy.integrate.solve_ivp``, DOP853) and terminal event functions.  It deliberately
imports nothing from ``rockflex``: it is the yardstick the fast event-driven engine is
checked against, so it is written to be read, not to be fast.

Physics (paper Sections 2.1 and 2.3, Eqs 1-6 and 19-21; DESIGN.md Section 1)
-----------------------------------------------------------------------------
SI units, ``g`` = 9.81 m/s^2 by default.  N floor masses ``m`` (diagonal mass matrix),
lateral stiffness ``k`` (N x N), damping ``c`` (N x N), floor heights ``h`` above the base
(foundation) or above the top of the columns (podium).  ``u`` are the floor displacements
relative to the base / cap beam, ``iota`` a vector of ones, ``ag(t)`` the ground
acceleration.

Sign convention: ``theta > 0`` is rotation about the RIGHT pivot (``s = +1``), ``theta < 0``
about the LEFT pivot (``s = -1``).  A positive overturning moment ``M_o`` starts rotation
about the left pivot.

At rest (both bases, Eq 1)::

    m u'' + c u' + k u = -m iota ag,          theta = theta' = 0.

Foundation (half width B, base mass m_b)::

    m_t = sum(m) + m_b,  L0 = sum(m h),  I = sum(m (h^2 + B^2)) + m_b B^2,
    K_theta = L0 g,      M_r = m_t g B,  theta_ov = M_r / K_theta = m_t B / L0,
    M_o = h^T m (u'' + iota ag)                                      (Eq 2)
    [I, (m h)^T; m h, m] [theta''; u''] + [0, 0; 0, c] [theta'; u']
        + [-K_theta, 0; 0, k] [theta; u] + [s M_r; 0] = -[L0; m iota] ag   (Eq 3)
    impact (VVEL, Eq 6):  u' <- u' + h theta',  theta' <- 0  (back at rest).

Podium (N_c columns of half height H, half width B, mass m_c; cap beam mass m_b)::

    M_theta = N_c m_c + 2 m_b + 2 sum(m),  R^2 = B^2 + H^2,
    I = (4/3) N_c m_c R^2 + 4 m_b R^2 + 4 sum(m) R^2,
    K_theta = M_theta g H,  M_r = M_theta g B,  theta_ov = B / H,
    M_o = M_theta H ag + 2 H iota^T m u''                            (Eq 19)
    [I, 2H (m iota)^T; 2H m iota, m] [theta''; u''] + [0, 0; 0, c] [theta'; u']
        + [-K_theta, 0; 0, k] [theta; u] + [s M_r; 0] = -[M_theta H; m iota] ag  (Eq 20)
    impact (Housner type, Eq 21 with N = N_c):  theta' <- r theta', u' unchanged, the
    rotation continues about the other pivot;
    r = 1 - 2 sin^2(alpha) (N_c m_c + 4 m_b + 4 sum(m)) / ((4/3) N_c m_c + 4 m_b + 4 sum(m)),
    alpha = atan(B / H).  If the post-impact |theta'| < ``rest_velocity`` the podium comes
    to rest (theta' <- 0, u' kept).

Gravity (P-Δ), ``gravity="p-delta"``
-------------------------------------
The quadratic terms of the gravity potential the equations above drop (Acikgoz &
DeJong 2014, linearized).  Story ``j`` (height ``dh_j``, weight above it
``N_j = g sum_{i>=j} m_i``) is a chord between floors: its drift ``d_j = u_j - u_{j-1}``
lowers everything above by ``d_j^2 / (2 dh_j)``, which replaces ``k`` by
``k - D^T diag(N_j / dh_j) D`` (``D`` the drift matrix) in every phase.  On a foundation
the floors tilt with the base: the potential holds ``-g theta sum_i m_i u_i``, i.e.
``K[theta, u] = K[u, theta] = -g m`` while rocking, and ``M_o`` gains ``-g m^T u``;
``theta_ov`` is then the static equilibrium of the rocking phase, ``-(K^-1 [M_r; 0])_0``.
A podium's cap translates without rotating: the story term only.  The base shear stays
``iota^T k u`` with the elastic ``k``.

Hybrid logic
------------
* Uplift guard (at rest): ``|M_o| > M_r``.  It is checked at once whenever a rest phase
  starts (t_0, after a foundation impact, after a podium comes to rest), and otherwise
  located as an upward zero crossing of ``M_o - M_r`` (-> left pivot) or ``-M_o - M_r``
  (-> right pivot).
* Impact guard (rocking about ``s``): ``s theta`` crossing zero downward.
* Overturning guard (rocking): ``s theta`` reaching ``theta_ov``; the run stops there.

Numerics
--------
All three phases are linear, ``y' = A y + b + e ag(t)``, with the state
``y = [theta, u_1..u_N, theta', u'_1..u'_N]`` (the at-rest phase simply keeps theta and
theta' at zero).  The record is linear between samples, so each sample interval is
integrated by its own ``solve_ivp`` call (the solution is smooth inside an interval and
DOP853 keeps its full order); every event also restarts the integration with the reset
applied.

Guards are located by ``solve_ivp``'s terminal events, which compare signs at step
points only.  A guard that goes past its threshold and back inside one step (|M_o|
exceeding M_r by less than ~1e-3 relative, theta touching zero, theta peaking beyond
theta_ov) would be missed, so the extremum of each guard (a zero of dM_o/dt, resp.
theta') is tracked by a non-terminal event; if the guard is past its threshold there,
the crossing is located by bisection on the dense output between the last step point
and the extremum (``_hidden_crossing``).

Grazing and time advancing.  A rocking phase that starts at a located uplift has
theta = theta' = 0 and theta'' = 0 (|M_o| = M_r exactly), so ``s theta`` leaves zero at
third order; a podium phase after an impact leaves zero at first order.  Either way the
impact guard is *zero* at the start of the call, and scipy reports a crossing at the
very start whenever the first step ends with ``s theta <= 0`` (a first step longer than
a short excursion).  Hence, for a call that starts at theta = 0:

1. the first step is limited to 1/8 of the excursion duration predicted by the Taylor
   cubic ``s (theta'(0) t + theta''(0) t^2/2 + theta'''(0) t^3/6)``
   (``_first_step_bound``);
2. if an impact is still reported at the start of the call, the call is repeated with a
   first step 100x shorter (up to 7 times), so the first accepted step ends with
   ``s theta > 0`` and every later crossing is a genuine sign change;
3. safety net: an impact reported with no advance in time even so is not an impact but
   an excursion too short to resolve; the structure is put at rest (a phantom uplift at
   that instant is withdrawn, otherwise a ``"rest"`` event is recorded) and the
   immediate uplift check is skipped once, so the logic cannot cycle.

A podium whose next excursion would last less than ``_ZENO_TIME * max(1, |t|)`` (the
Zeno tail of an impact cascade, relevant with ``rest_velocity = 0``) is brought to rest:
such an excursion cannot be resolved in floating-point time.  Finally two counters
refuse to handle more than a few events at one instant, or thousands within a
microsecond: time always advances, or a RuntimeError says why not.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

__all__ = ["reference_response"]

#: Events at one and the same instant that are legitimate: (podium) impact -> rest ->
#: uplift, (foundation) impact -> uplift.  More than this means the logic is cycling.
_MAX_EVENTS_AT_ONE_INSTANT = 8

#: Numerical Zeno limit [s per s of simulated time]: a podium excursion predicted to last
#: less than ``_ZENO_TIME * max(1, |t|)`` cannot be resolved in floating-point time (event
#: times are only located to ~1e-15 |t|), so the podium is brought to rest instead.
_ZENO_TIME = 1e-9

#: Burst guard: more than this many events inside ``_BURST_WINDOW`` seconds is a cycle.
_MAX_EVENTS_IN_BURST = 5000
_BURST_WINDOW = 1e-6


@dataclass
class _Model:
    """All numbers of one building-on-base system (private)."""

    kind: str  # "foundation" | "podium"
    m: np.ndarray  # (N,) floor masses
    k: np.ndarray  # (N, N)
    c: np.ndarray  # (N, N)
    h: np.ndarray  # (N,) heights
    g: float
    M_r: float  # resisting moment
    K_theta: float  # negative (destabilising) rotational stiffness magnitude
    theta_ov: float  # overturning angle of the linearized equations
    restitution: float | None  # podium only
    # mass-matrix coupling vector a (rocking row), rotational inertia, excitation L
    a: np.ndarray
    inertia: float
    L: float
    # state-space matrices, keyed by phase: 0 rest, +1 right pivot, -1 left pivot
    A: dict
    b: dict
    e: dict
    H: float | None = None  # podium column half height
    M_theta: float | None = None  # podium mass term M_theta
    k_dyn: np.ndarray | None = None  # stiffness in the equations (k, or k - k_G with P-Delta)
    tilt: np.ndarray | None = None  # K[theta, u] (-g m on a foundation with P-Delta)

    @property
    def n(self) -> int:
        return self.m.size

    # -- overturning moment at rest (Eq 2 / Eq 19) ------------------------------------
    def overturning_moment(self, y: np.ndarray, ag: float) -> float:
        """M_o of the structure at rest in state ``y`` under ground acceleration ``ag``."""
        n = self.n
        u, v = y[1:n + 1], y[n + 2:]
        # Eq 1 solved for the relative accelerations; m (u'' + iota ag) is then the
        # absolute inertia force -(c u' + k u), written without the cancellation.
        inertia_force = -(self.c @ v + self.k_dyn @ u)  # = m (u'' + iota ag)
        if self.kind == "foundation":
            return float(self.h @ inertia_force + self.tilt @ u)  # h^T m (u'' + iota ag) [- g m^T u]
        udd = inertia_force / self.m - ag  # relative accelerations u''
        H, M_theta = self.H, self.M_theta
        return float(M_theta * H * ag + 2.0 * H * (self.m @ udd))


def _story_p_delta(m: np.ndarray, h: np.ndarray, g: float) -> np.ndarray:
    """``D^T diag(N_j / dh_j) D``: the story P-Delta geometric stiffness."""
    n = m.size
    D = np.eye(n) - np.eye(n, k=-1)  # row j: the drift of story j
    dh = np.diff(np.concatenate(([0.0], h)))
    weight_above = g * np.cumsum(m[::-1])[::-1]
    return D.T @ np.diag(weight_above / dh) @ D


def _build_model(mass, stiffness, damping, heights, base: dict, g: float, gravity: str = "none") -> _Model:
    m = np.asarray(mass, dtype=float).reshape(-1)
    n = m.size
    if n < 1 or not np.all(np.isfinite(m)) or np.any(m <= 0):
        raise ValueError("mass: floor masses must be a non-empty vector of positive numbers")
    k = np.asarray(stiffness, dtype=float)
    if k.shape != (n, n) or not np.all(np.isfinite(k)):
        raise ValueError(f"stiffness: must be a finite {n}x{n} matrix")
    c = np.zeros((n, n)) if damping is None else np.asarray(damping, dtype=float)
    if c.shape != (n, n) or not np.all(np.isfinite(c)):
        raise ValueError(f"damping: must be a finite {n}x{n} matrix")
    h = np.asarray(heights, dtype=float).reshape(-1)
    if h.size != n or not np.all(np.isfinite(h)):
        raise ValueError(f"heights: must be {n} finite floor heights")
    if not (g > 0):
        raise ValueError("g: must be positive")
    if not isinstance(base, dict) or "kind" not in base:
        raise ValueError("base: must be a dict with a 'kind'")
    kind = base["kind"]
    msum = float(m.sum())
    if gravity not in ("none", "p-delta"):
        raise ValueError(f"gravity: must be 'none' or 'p-delta', got {gravity!r}")
    k_dyn = k - _story_p_delta(m, h, g) if gravity == "p-delta" else k
    tilt = -g * m if (gravity == "p-delta" and kind == "foundation") else np.zeros(n)

    if kind == "foundation":
        B = float(base["half_width"])
        m_b = float(base.get("mass", 0.0))
        if not (B > 0) or m_b < 0:
            raise ValueError("base: half_width must be > 0 and mass >= 0")
        m_t = msum + m_b
        L0 = float(m @ h)
        if not (L0 > 0):
            raise ValueError("heights: sum(m h) must be positive")
        inertia = float(m @ (h**2 + B**2) + m_b * B**2)
        a = m * h  # coupling (m h)
        L = L0  # excitation of the rocking row
        K_theta = L0 * g
        M_r = m_t * g * B
        theta_ov = M_r / K_theta  # = m_t B / L0
        restitution = None
        extra = {}
    elif kind == "podium":
        Nc = float(base["columns"])
        H = float(base["column_half_height"])
        B = float(base["column_half_width"])
        m_c = float(base["column_mass"])
        m_b = float(base["cap_mass"])
        if not (Nc > 0 and H > 0 and B > 0) or m_c < 0 or m_b < 0:
            raise ValueError("base: columns, column_half_height, column_half_width must be > 0,"
                             " masses >= 0")
        M_theta = Nc * m_c + 2.0 * m_b + 2.0 * msum
        R2 = B**2 + H**2
        inertia = (4.0 / 3.0) * Nc * m_c * R2 + 4.0 * m_b * R2 + 4.0 * msum * R2
        a = 2.0 * H * m  # coupling 2H (m iota)
        L = M_theta * H
        K_theta = M_theta * g * H
        M_r = M_theta * g * B
        theta_ov = B / H
        alpha = math.atan(B / H)
        restitution = 1.0 - 2.0 * math.sin(alpha) ** 2 * (
            (Nc * m_c + 4.0 * m_b + 4.0 * msum)
            / ((4.0 / 3.0) * Nc * m_c + 4.0 * m_b + 4.0 * msum))
        if not (restitution > 0):
            raise ValueError(f"base: restitution r = {restitution:.4g} <= 0; columns too squat"
                             " for Housner's impact model")
        extra = {"H": H, "M_theta": M_theta}
    else:
        raise ValueError(f"base.kind: unknown kind {kind!r} (foundation | podium)")

    # --- state-space matrices -------------------------------------------------------
    ndof = n + 1
    # rocking phase: M q'' + C q' + K q + s [M_r; 0] = -G ag,  q = [theta, u]
    M = np.zeros((ndof, ndof))
    M[0, 0] = inertia
    M[0, 1:] = a
    M[1:, 0] = a
    M[1:, 1:] = np.diag(m)
    C = np.zeros((ndof, ndof))
    C[1:, 1:] = c
    K = np.zeros((ndof, ndof))
    K[0, 0] = -K_theta
    K[1:, 1:] = k_dyn
    K[0, 1:] = tilt
    K[1:, 0] = tilt
    G = np.concatenate(([L], m))
    Fr = np.zeros(ndof)
    Fr[0] = M_r
    Minv = np.linalg.inv(M)
    if gravity == "p-delta":
        theta_ov = float(-np.linalg.solve(K, Fr)[0])  # static equilibrium K q + [M_r; 0] = 0

    A, b, e = {}, {}, {}
    for s in (+1, -1):
        As = np.zeros((2 * ndof, 2 * ndof))
        As[:ndof, ndof:] = np.eye(ndof)
        As[ndof:, :ndof] = -Minv @ K
        As[ndof:, ndof:] = -Minv @ C
        A[s] = As
        b[s] = np.concatenate((np.zeros(ndof), -s * (Minv @ Fr)))
        e[s] = np.concatenate((np.zeros(ndof), -(Minv @ G)))
    # rest phase: theta = theta' = 0 held; m u'' = -c u' - k u - m iota ag
    A0 = np.zeros((2 * ndof, 2 * ndof))
    A0[1:ndof, ndof + 1:] = np.eye(n)
    A0[ndof + 1:, 1:ndof] = -k_dyn / m[:, None]
    A0[ndof + 1:, ndof + 1:] = -c / m[:, None]
    A[0] = A0
    b[0] = np.zeros(2 * ndof)
    e0 = np.zeros(2 * ndof)
    e0[ndof + 1:] = -1.0
    e[0] = e0

    return _Model(kind=kind, m=m, k=k, c=c, h=h, g=g, M_r=M_r, K_theta=K_theta,
                  theta_ov=theta_ov, restitution=restitution, a=a, inertia=inertia, L=L,
                  A=A, b=b, e=e, k_dyn=k_dyn, tilt=tilt, **extra)


def _first_step_bound(model: _Model, phase: int, y: np.ndarray, ag: float,
                      slope: float) -> float:
    """Predicted duration of an excursion that starts at theta = 0 (inf if none).

    ``s theta(t)`` is expanded to third order about the start; the first positive root
    of ``s(theta' + theta'' t/2 + theta''' t^2/6)`` is where the excursion would return to
    zero.  Inside a sample interval ``y'' = A y' + e ag'`` (ag' the record's slope).
    """
    s = phase
    n1 = model.n + 1
    A, b, e = model.A[s], model.b[s], model.e[s]
    yd = A @ y + b + e * ag
    ydd = A @ yd + e * slope
    a1, a2, a3 = s * y[n1], s * yd[n1], s * ydd[n1]
    # sign of s theta just after the start: first non-zero Taylor coefficient
    leading = next((x for x in (a1, a2, a3) if x != 0.0), 0.0)
    if leading <= 0.0:
        return math.inf  # does not leave on the rocking side: nothing to protect
    roots = np.roots([a3 / 6.0, a2 / 2.0, a1]) if (a3 or a2) else np.array([])
    pos = [r.real for r in np.atleast_1d(roots)
           if abs(r.imag) <= 1e-12 * abs(r) and r.real > 0.0]
    return min(pos) if pos else math.inf


def _hidden_crossing(sol, guards, extremum_times, t_start: float, t_stop: float):
    """A guard crossing that scipy cannot see: in and out again inside one step.

    scipy compares the sign of each guard at consecutive step points only, so a guard
    that goes past its threshold and back within one step (|M_o| exceeding M_r by a
    little, theta touching zero, theta peaking beyond theta_ov) is missed.  Such an
    excursion contains an extremum of the guard (a zero of dM_o/dt, resp. theta'),
    located by a non-terminal event.  If the guard is past its threshold there, the
    crossing lies between the last step point before the extremum (where the guard was
    still on the safe side) and the extremum, and is found by bisection on the dense
    output.  Returns ``(t, name, y)`` of the earliest such crossing before ``t_stop``,
    or None.
    """
    steps = np.asarray(sol.t)
    for t_x in np.sort(np.asarray(extremum_times, dtype=float)):
        if not (t_start < t_x < t_stop):
            continue
        y_x = sol.sol(t_x)
        found = []
        for fn, name in guards:
            past = fn(t_x, y_x) * fn.direction  # > 0: past the threshold
            if past <= 0:
                continue
            t_l = float(steps[steps < t_x][-1])
            if fn(t_l, sol.sol(t_l)) * fn.direction >= 0:
                # only at a phase start (guard exactly zero there): move off the start
                probes = t_l + (t_x - t_l) * np.logspace(-12, 0, 49)[:-1]
                safe = [tp for tp in probes if fn(tp, sol.sol(tp)) * fn.direction < 0]
                if not safe:
                    continue
                t_l = safe[0]
            t_c = brentq(lambda tt, fn=fn: fn(tt, sol.sol(tt)), t_l, t_x,
                         xtol=4 * np.finfo(float).eps, rtol=4 * np.finfo(float).eps)
            found.append((float(t_c), name, sol.sol(t_c)))
        if found:
            return min(found, key=lambda x: x[0])
    return None


def reference_response(mass, stiffness, damping, heights, base: dict, time, acceleration, *,
                       rest_velocity: float = 0.0, rest_amplitude: float = 0.0, rtol: float = 1e-10,
                       atol: float = 1e-13, g: float = 9.81, gravity: str = "none") -> dict:
    """Response of a building on a rocking foundation or podium to a ground motion.

    Parameters
    ----------
    mass : (N,) floor masses [kg] (diagonal mass matrix).
    stiffness : (N, N) lateral stiffness [N/m].
    damping : (N, N) damping [N s/m], or None for none.
    heights : (N,) floor heights above the base / cap beam [m].
    base : ``{"kind": "foundation", "half_width": B, "mass": m_b}`` or
        ``{"kind": "podium", "columns": N_c, "column_half_height": H,
        "column_half_width": B, "column_mass": m_c, "cap_mass": m_b}`` [m, kg].
    time, acceleration : record samples [s], [m/s^2]; the ground acceleration is linear
        between samples.  The run starts at ``time[0]`` at rest with zero state and ends
        at ``time[-1]``.
    rest_velocity : podium only: after an impact, ``|theta'| < rest_velocity`` [rad/s]
        brings the podium to rest.  Ignored for the foundation (VVEL always ends at rest).
    rest_amplitude : podium only: so does a rebound whose height ``theta'^2 / (2|theta''|)``
        (theta'' pointing back to zero) is below ``rest_amplitude`` [rad].
    rtol, atol : DOP853 tolerances.
    g : gravity [m/s^2].
    gravity : "none" (the equations above) or "p-delta" (with the gravity terms, see
        the module docstring).

    Returns
    -------
    dict with
      ``theta_max`` [rad]: max |theta| over the record's sample times and event instants
        (up to the overturning instant, where it equals ``overturning_angle``);
      ``roof_displacement_max`` [m]: max |u_N| (top floor, relative) over the same instants;
      ``base_shear_max`` [N]: max |iota^T k u| over the same instants;
      ``uplifts``, ``impacts``: numbers of ``"uplift"`` and ``"impact"`` events;
      ``overturned`` (bool), ``overturning_time`` [s] or None;
      ``events``: list of ``(time, kind, pivot)``, kind ``"uplift"`` (pivot about which
        rotation starts), ``"impact"`` (pivot the body was rocking about when it landed),
        ``"rest"`` (podium comes to rest; pivot as for the impact just before),
        ``"overturn"`` (pivot of the phase); pivot +1 right, -1 left;
      ``event_states``: list aligned with ``events`` of ``(state_before, state_after)``,
        each ``[theta, u_1..u_N, theta', u'_1..u'_N]`` (equal except across resets);
      ``time`` (n,), ``theta`` (n,), ``roof_displacement`` (n,), ``base_shear`` (n,),
        ``state`` (n, 2N+2): values at the record's sample times (NaN after overturning;
        at a sample that coincides with an event, the post-reset state);
      ``overturning_angle`` [rad], ``resisting_moment`` [N m], ``restitution`` (podium r,
        None for the foundation).
    """
    model = _build_model(mass, stiffness, damping, heights, base, g, gravity)
    t_rec = np.asarray(time, dtype=float).reshape(-1)
    a_rec = np.asarray(acceleration, dtype=float).reshape(-1)
    if t_rec.size < 2 or a_rec.shape != t_rec.shape:
        raise ValueError("time, acceleration: need two or more samples of equal length")
    if not (np.all(np.isfinite(t_rec)) and np.all(np.isfinite(a_rec))):
        raise ValueError("time, acceleration: must be finite")
    if np.any(np.diff(t_rec) <= 0):
        raise ValueError("time: must be strictly increasing")
    if rest_velocity < 0:
        raise ValueError("rest_velocity: must be >= 0")

    n = model.n
    n1 = n + 1  # index of theta' in the state
    size = 2 * n1
    shear_row = model.k.sum(axis=0)  # iota^T k

    state_series = np.full((t_rec.size, size), np.nan)
    y = np.zeros(size)
    state_series[0] = y
    phase = 0  # 0 rest, +1 right pivot, -1 left pivot
    events: list[tuple[float, str, int]] = []
    event_states: list[tuple[np.ndarray, np.ndarray]] = []
    peaks = {"theta": 0.0, "roof": 0.0, "shear": 0.0}
    overturned = False
    overturning_time = None
    check_uplift_now = True  # immediate uplift check when a rest phase starts
    same_instant = [None, 0]  # (time of last event, events handled at that time)
    burst = [-math.inf, 0]  # (start of the current burst window, events in it)

    def note_peaks(yy):
        peaks["theta"] = max(peaks["theta"], abs(yy[0]))
        peaks["roof"] = max(peaks["roof"], abs(yy[n]))
        peaks["shear"] = max(peaks["shear"], abs(float(shear_row @ yy[1:n1])))

    def record(t_e, kind, pivot, before, after):
        if same_instant[0] == t_e:
            same_instant[1] += 1
            if same_instant[1] > _MAX_EVENTS_AT_ONE_INSTANT:
                raise RuntimeError(f"reference_response: more than {_MAX_EVENTS_AT_ONE_INSTANT}"
                                   f" events at t = {t_e!r}; the hybrid logic is cycling")
        else:
            same_instant[:] = [t_e, 1]
        if t_e - burst[0] > _BURST_WINDOW:
            burst[:] = [t_e, 0]
        burst[1] += 1
        if burst[1] > _MAX_EVENTS_IN_BURST:
            raise RuntimeError(f"reference_response: more than {_MAX_EVENTS_IN_BURST} events"
                               f" within {_BURST_WINDOW} s after t = {burst[0]!r}")
        events.append((float(t_e), kind, int(pivot)))
        event_states.append((before.copy(), after.copy()))

    for j in range(t_rec.size - 1):
        t_a, t_b = t_rec[j], t_rec[j + 1]
        a_a = a_rec[j]
        slope = (a_rec[j + 1] - a_a) / (t_b - t_a)

        def ag(tt, a_a=a_a, t_a=t_a, slope=slope):
            return a_a + slope * (tt - t_a)

        t_now = t_a
        while True:
            # -- immediate uplift check at the start of a rest phase ------------------
            if phase == 0 and check_uplift_now:
                M_o = model.overturning_moment(y, ag(t_now))
                if abs(M_o) > model.M_r:
                    phase = -1 if M_o > 0 else +1
                    record(t_now, "uplift", phase, y, y)
                    continue
            check_uplift_now = True
            if t_now >= t_b:
                break

            # -- integrate the current phase up to the next sample or event -----------
            A, bb, ee = model.A[phase], model.b[phase], model.e[phase]

            def rhs(tt, yy, A=A, bb=bb, ee=ee):
                return A @ yy + bb + ee * ag(tt)

            first_step = None
            if phase == 0:
                def up_left(tt, yy):  # M_o > M_r  -> rotation about the left pivot
                    return model.overturning_moment(yy, ag(tt)) - model.M_r

                def up_right(tt, yy):  # M_o < -M_r -> rotation about the right pivot
                    return -model.overturning_moment(yy, ag(tt)) - model.M_r

                def extremum(tt, yy, rhs=rhs, slope=slope):  # dM_o/dt: M_o is linear in (y, ag)
                    return model.overturning_moment(rhs(tt, yy), slope)

                guards = [(up_left, "uplift_left"), (up_right, "uplift_right")]
                for fn, _ in guards:
                    fn.terminal, fn.direction = True, +1
            else:
                s = phase

                def impact(tt, yy, s=s):
                    return s * yy[0]

                def overturn(tt, yy, s=s):
                    return s * yy[0] - model.theta_ov

                def extremum(tt, yy):  # theta'
                    return yy[n1]

                impact.terminal, impact.direction = True, -1
                overturn.terminal, overturn.direction = True, +1
                guards = [(impact, "impact"), (overturn, "overturn")]
                if y[0] == 0.0:  # phase start: keep the first step inside the excursion
                    span = t_b - t_now
                    delta = _first_step_bound(model, phase, y, ag(t_now), slope)
                    if math.isfinite(delta) and delta / 8.0 < span:
                        first_step = max(delta / 8.0, 1e-300)
            extremum.terminal, extremum.direction = False, 0

            starts_at_zero = phase != 0 and y[0] == 0.0
            for _attempt in range(8):
                sol = solve_ivp(rhs, (t_now, t_b), y, method="DOP853", rtol=rtol, atol=atol,
                                events=[fn for fn, _ in guards] + [extremum],
                                first_step=first_step, dense_output=True)
                if sol.status < 0:
                    raise RuntimeError(f"reference_response: solver failed at t = {t_now}:"
                                       f" {sol.message}")
                no_advance = (sol.status == 1 and len(sol.t_events[0])
                              and sol.t_events[0][0] == t_now)
                if not (starts_at_zero and no_advance):
                    break
                # The first step jumped over the whole excursion (its return is set by
                # terms beyond the Taylor cubic): retry with a 100x shorter first step.
                first_step = (first_step or (t_b - t_now)) / 100.0
                if first_step < 1e-13 * max(1.0, abs(t_now)):
                    break  # leave it to the safety net below
            fired = [(tev[0], name, yev[0]) for (tev, yev, (_, name))
                     in zip(sol.t_events, sol.y_events, guards) if sol.status == 1 and len(tev)]
            t_stop = min(ev[0] for ev in fired) if fired else t_b
            hidden = _hidden_crossing(sol, guards, sol.t_events[-1], t_now, t_stop)
            if hidden is not None:
                fired = [hidden]
            if not fired:
                t_now, y = t_b, sol.y[:, -1].copy()
                continue
            t_e, name, y_e = min(fired, key=lambda x: x[0])
            y_e = np.array(y_e, dtype=float)
            call_start = t_now
            t_now = float(t_e)
            note_peaks(y_e)

            # -- event handling (resets) ----------------------------------------------
            if name in ("uplift_left", "uplift_right"):
                y = y_e
                y[0] = y[n1] = 0.0
                phase = -1 if name == "uplift_left" else +1
                record(t_now, "uplift", phase, y, y)
                continue

            s = phase
            if name == "overturn":
                y = y_e
                record(t_now, "overturn", s, y, y)
                overturned = True
                overturning_time = t_now
                break

            # impact: theta back to zero
            before = y_e.copy()
            y = y_e
            y[0] = 0.0
            if t_now == call_start:
                # Safety net: no advance in time -> an excursion too short to resolve.
                y[n1] = 0.0
                phase = 0
                if events and events[-1][1] == "uplift" and events[-1][0] == t_now:
                    events.pop()  # the uplift never moved theta: withdraw it
                    event_states.pop()
                else:  # report it with the pivot of the impact that began the excursion
                    pivot = events[-1][2] if events and events[-1][1] == "impact" else s
                    record(t_now, "rest", pivot, before, y)
                check_uplift_now = False
                continue

            if model.kind == "foundation":
                # VVEL (Eq 6): keep the horizontal velocities of the masses
                y[n1 + 1:] = y[n1 + 1:] + model.h * y[n1]
                y[n1] = 0.0
                phase = 0
                record(t_now, "impact", s, before, y)
            else:
                # Housner-type (Eq 21): theta' <- r theta', u' unchanged, other pivot
                y[n1] = model.restitution * y[n1]
                phase = -s
                record(t_now, "impact", s, before, y)
                flight = _first_step_bound(model, phase, y, ag(t_now), slope)
                theta_dd = phase * (model.A[phase] @ y + model.b[phase] + model.e[phase] * ag(t_now))[n1]
                low = theta_dd < 0.0 and y[n1] ** 2 < -2.0 * theta_dd * rest_amplitude
                if (abs(y[n1]) < rest_velocity or low
                        or flight < _ZENO_TIME * max(1.0, abs(t_now))):
                    before_rest = y.copy()
                    y[n1] = 0.0
                    phase = 0
                    record(t_now, "rest", s, before_rest, y)

        if overturned:
            if overturning_time == t_b:  # overturned exactly at a sample
                state_series[j + 1] = y
            break
        state_series[j + 1] = y
        note_peaks(y)

    theta_series = state_series[:, 0].copy()
    roof_series = state_series[:, n].copy()
    shear_series = state_series[:, 1:n1] @ shear_row
    return {
        "theta_max": peaks["theta"],
        "roof_displacement_max": peaks["roof"],
        "base_shear_max": peaks["shear"],
        "uplifts": sum(1 for ev in events if ev[1] == "uplift"),
        "impacts": sum(1 for ev in events if ev[1] == "impact"),
        "overturned": overturned,
        "overturning_time": overturning_time,
        "events": events,
        "event_states": event_states,
        "time": t_rec.copy(),
        "theta": theta_series,
        "roof_displacement": roof_series,
        "base_shear": shear_series,
        "state": state_series,
        "overturning_angle": model.theta_ov,
        "resisting_moment": model.M_r,
        "restitution": model.restitution,
    }
