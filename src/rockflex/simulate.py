"""Time-history response of a rocking system to a ground motion.

:func:`simulate` builds the :class:`~rockflex.model.hybrid.HybridSystem` of the requested
model (full: all N modes; surrogate: ``modes`` modes, default 1 — the paper's 2DOF),
runs the one compiled integrator of :mod:`rockflex.engine.kernel` and wraps what it
returns in a :class:`Response`.
"""
from __future__ import annotations

import math
import warnings
import weakref
from dataclasses import dataclass, field
from functools import cached_property
from typing import NamedTuple

import numpy as np

from .constants import G
from .display import html_table
from .engine import kernel
from .engine.coefficients import nominal_steps
from .engine.events import EVENT_NAMES, OK, Status
from .engine.records import (
    COUNT_IMPACTS,
    COUNT_UPLIFTS,
    PEAK_LIFT_OFF_TIME,
    PEAK_REACTION,
    PEAK_ROOF,
    PEAK_SHEAR,
    PEAK_THETA,
    WORK_DAMPING,
    WORK_GROSS,
    WORK_IMPACT_LOSS,
    WORK_INPUT,
    Outcome,
    Step,
    contact_record,
    dense_size,
    empty_buffers,
    inertia_record,
    new_workspace,
)
from .errors import InputError
from .model import contact as contact_model
from .model import overturning as overturning_rule
from .model.gravity import with_gravity
from .model.ground_motion import Record
from .model.hybrid import OUT_MO, OUT_ROOF, OUT_SHEAR, REST, ROCK, HybridSystem, decompose
from .model.residual import ModeAccelerationSystem
from .model.rocking import RockingSystem

MODELS = ("full", "surrogate", "surrogate-ma")
"""The models: all N modes; k modes (Eq 12 / 23); k modes with the truncated modes' quasi-static
response recovered in the displacements and base shear (:mod:`rockflex.model.residual`)."""

_STEPS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
# HybridSystem → {(h, energy): Step}: the nominal-step coefficients, computed once per
# system and step length (sweeps run many records of one dt on one system)


def step_coefficients(hs: HybridSystem, h: float, energy: bool = True) -> Step:
    """The :class:`~rockflex.engine.records.Step` of ``hs`` for steps of length h [s], with
    the energy quadrature nodes if ``energy`` (cached per system and h; coefficients with
    the nodes serve a run without energy too)."""
    set_up_steps([hs], h, energy)
    return _cached_step(hs, h, energy)


def set_up_steps(systems, h: float, energy: bool = True):
    """:func:`step_coefficients` of many systems at once, cached for each as it caches
    them: their eigen-decompositions (:func:`~rockflex.model.hybrid.decompose`) and steps
    (:func:`~rockflex.engine.coefficients.nominal_steps`) together, the numbers of one at a
    time in a fraction of the numpy calls (a sweep's chunk sets up its systems together)."""
    todo = [hs for hs in {id(hs): hs for hs in systems}.values() if _cached_step(hs, h, energy) is None]
    if todo:
        decompose(todo)
        made = nominal_steps([hs.kernel_arrays() for hs in todo], h, energy, [hs.damping_diag for hs in todo])
        for hs, step in zip(todo, made):
            _STEPS.setdefault(hs, {})[(h, energy)] = step


def _cached_step(hs: HybridSystem, h: float, energy: bool) -> Step | None:
    """The cached Step of ``hs`` and h that serves ``energy`` (one with the energy forms
    serves a run without them too), or None."""
    steps = _STEPS.get(hs, {})
    return steps[(h, True)] if (h, True) in steps else steps.get((h, energy))


SLENDER_LIMIT = 0.3
"""|θ| [rad] beyond which the linearized moments (sin θ ≈ θ, cos θ ≈ 1) err by more than 1.5 %."""


class NumericalWarning(UserWarning):
    """A numerical concern about a run (e.g. an ill-conditioned eigenbasis); also kept
    in :attr:`Response.warnings`."""


class LiftOffWarning(UserWarning):
    """A run in which a contact reaction turned negative (:attr:`Response.lifted_off`):
    the body would have left its pivot, and the model's contact assumption broke there."""


@dataclass
class Event:
    """An event of a run: ``time`` [s], ``kind`` ("uplift", "impact", "rest",
    "overturn") and ``pivot`` (+1 right, −1 left, 0 none)."""

    time: float
    kind: str
    pivot: int


@dataclass(eq=False)
class Response:
    """The response of one run. Peaks are maxima of absolute values over the record's
    samples and the event instants.

    Attributes
    ----------
    model, modes : what was run
    theta_max : peak |θ| [rad]
    roof_displacement_max : peak |u_N| (top floor, relative to the base) [m]
    base_shear_max : peak |V_b| = |ιᵀ k_s u_s| [N]
    overturned : bool; ``overturning_time`` [s] or None
    overturning : the rule that decided it ("free-motion" or "threshold",
        :mod:`rockflex.model.overturning`); ``overturning_bound`` the |θ| [rad] at which the
        run would stop; ``overturning_decided_by`` "bound", "free motion", "threshold" or
        None; ``tail_duration`` [s] of zero input appended after the record (the series
        and peaks include it). Under "free-motion" ``theta_max`` may exceed θ_ov.
    uplifts, impacts : event counts
    lifted_off : bool, a contact reaction turned negative (:mod:`rockflex.model.contact`);
        ``lift_off_time`` [s] the first sample or event at which it was, or None;
        ``pivot_reaction_min`` the least reaction over the weight its contact carries
        (foundation: the pivot, ``N/(m_t g)``; podium: the least of the columns under the
        cap and on the ground); ``lift_off_contact`` the contact that governs it
    events : list of :class:`Event`
    energy_balance_error : relative error of input work = kinetic + strain + gravity +
        damping + impact losses, relative to the gross input work Σ|∫P_in dt| (the input
        work summed step by step in absolute value; None when ``energy=False``)
    energy : dict of the terms [J]
    warnings : list of numerical warnings (also issued as :class:`NumericalWarning`)
    """

    model: str
    modes: int
    theta_max: float
    roof_displacement_max: float
    base_shear_max: float
    overturned: bool
    overturning_time: float | None
    uplifts: int
    impacts: int
    energy_balance_error: float | None
    energy: dict | None
    warnings: list
    hybrid: HybridSystem = field(repr=False)
    record: Record = field(repr=False)
    _series: tuple | None = field(default=None, repr=False)
    _events: tuple = field(default=((), (), ()), repr=False)
    overturning: str = overturning_rule.DEFAULT_RULE
    overturning_bound: float = math.nan
    overturning_decided_by: str | None = None
    tail_duration: float = 0.0
    lifted_off: bool = False
    lift_off_time: float | None = None
    pivot_reaction_min: float = 1.0
    lift_off_contact: str | None = None

    @cached_property
    def events(self) -> list:
        """The events of the run, in order: a list of :class:`Event`."""
        t, k, p = self._events
        return [Event(float(t[i]), EVENT_NAMES[k[i]], int(p[i])) for i in range(len(t))]

    @property
    def has_series(self) -> bool:
        """Whether the run kept its time series (``series=True``)."""
        return self._series is not None

    @property
    def event_states(self) -> np.ndarray:
        """(E, n) the state x at each event of :attr:`events` (for an impact: just before
        its reset), ``x = [θ, q_1…q_k, θ̇, q̇_1…q̇_k]``; needs the time series."""
        if self._series is None:
            raise InputError("series", "this run kept no time series (series=False)")
        return self._series[3]

    # -- time series --------------------------------------------------------------

    @cached_property
    def _states(self):
        """Times (samples and event instants, sorted) and the real state x at each, the
        pivot, and the ground acceleration."""
        if self._series is None:
            raise InputError("series", "this run kept no time series (series=False)")
        y, phase, ev_t, ev_state, ev_pivot, n_done = self._series
        V = self.hybrid.kernel_arrays().V
        t = self.record.time[:n_done]
        x = np.empty((n_done, V.shape[1]))
        for p in (0, 1):
            sel = (phase[:n_done] != 0) if p == ROCK else (phase[:n_done] == 0)
            x[sel] = (y[:n_done][sel] @ V[p].T).real
        times = np.concatenate([t, ev_t])
        states = np.concatenate([x, ev_state])
        pivots = np.concatenate([phase[:n_done], ev_pivot])
        order = np.argsort(times, kind="stable")
        ag = np.interp(times[order], self.record.time, self.record.acceleration)
        return times[order], states[order], pivots[order], ag

    @property
    def time(self) -> np.ndarray:
        """(T,) instants of the series: record samples and event instants [s]."""
        return self._states[0]

    @property
    def theta(self) -> np.ndarray:
        """(T,) rocking angle θ [rad]."""
        return self._states[1][:, 0]

    @property
    def theta_dot(self) -> np.ndarray:
        return self._states[1][:, self.modes + 1]

    @property
    def q(self) -> np.ndarray:
        """(T, k) modal coordinates q_n (``u_s = Φ q``, unit-modal-mass shapes) [kg^½·m]."""
        return self._states[1][:, 1:self.modes + 1]

    @property
    def D(self) -> np.ndarray:
        """(T, k) the paper's modal coordinates ``D_n = q_n / Γ_n`` [m] (``u_s = Ψ D``);
        0 for a mode with no participation (Γ_n = 0), which has no D."""
        gamma = self.hybrid.system.building.modes.gamma[:self.modes]
        safe = np.where(gamma != 0.0, gamma, 1.0)
        return np.where(gamma != 0.0, self.q / safe, 0.0)

    @property
    def story_displacements(self) -> np.ndarray:
        """(T, N) floor displacements u_s relative to the base [m], rebuilt from the kept modes
        (with ``model="surrogate-ma"`` plus the truncated modes' quasi-static part)."""
        u = self.q @ self.hybrid.shapes.T
        return u + self._recovered[:, :-1] if self._recovered is not None else u

    @property
    def roof_displacement(self) -> np.ndarray:
        u = self.q @ self.hybrid.roof_row
        return u + self._recovered[:, -2] if self._recovered is not None else u

    @cached_property
    def _recovered(self):
        """(T, N + 1) the truncated modes' quasi-static story displacements and base shear of a
        :class:`~rockflex.model.residual.ModeAccelerationSystem`, else None."""
        if not getattr(self.hybrid, "recovers", False):
            return None
        times, x, piv, ag = self._states
        return self.hybrid.recovery(x, ag, piv)

    @property
    def modal_base_shears(self) -> np.ndarray:
        """(T, k) ``V_b,n = ω_n² m*_n D_n = ω_n² L^h_n q_n`` [N]."""
        return self.q * self.hybrid.shear_row

    @property
    def base_shear(self) -> np.ndarray:
        """(T,) ``V_b = ιᵀ k_s u_s`` [N] (with ``model="surrogate-ma"`` plus the truncated
        modes' quasi-static part)."""
        v = self.modal_base_shears.sum(axis=1)
        return v + self._recovered[:, -1] if self._recovered is not None else v

    @property
    def overturning_moment(self) -> np.ndarray:
        """(T,) ``M_o`` of Eq 15 / Eq 24 (the uplift criterion), with the modal
        accelerations of the fixed-base equations [N·m]."""
        times, x, piv, ag = self._states
        row = self.hybrid.outputs[0, 4]
        return x @ row + self.hybrid.mo_ground * ag

    @property
    def pivot(self) -> np.ndarray:
        """(T,) phase: 0 at rest, +1 rocking about the right pivot, −1 about the left."""
        return self._states[2].astype(int)

    @property
    def ground_acceleration(self) -> np.ndarray:
        return self._states[3]

    @property
    def pivot_reaction(self) -> np.ndarray:
        """(T,) the least contact reaction over the weight it carries (1 at rest; docs/physics.md,
        "Contact reactions"), from θ̈ = (A x + b_g ü_g + s b_r)_θ̇ of the rocking phase."""
        times, x, piv, ag = self._states
        hs, k = self.hybrid, self.modes
        thdd = x @ hs.A[ROCK, k + 1] + hs.b_ground[ROCK, k + 1] * ag + piv * hs.b_rock[k + 1]
        levers = np.array(list(contact_model.contact_levers(hs.system).values()))
        ratio = 1.0 + np.outer(piv * thdd, levers).min(axis=1) / G
        return np.where(piv != 0, ratio, 1.0)

    @property
    def validity(self) -> list:
        """Where this run left the model's validity domain (docs/physics.md, "Validity
        domain"), one sentence each; empty when it did not."""
        out = []
        if self.lifted_off:
            out.append(f"lift-off: the {self.lift_off_contact} contact's reaction fell to "
                       f"{self.pivot_reaction_min:.3g} of its weight at t = {self.lift_off_time:.4g} s "
                       "(the model holds the pivot down)")
        theta_ov = self.hybrid.overturning_angle
        if theta_ov > SLENDER_LIMIT or self.theta_max > SLENDER_LIMIT:
            big = max(theta_ov, self.theta_max)
            out.append(f"slenderness: |θ| reached {big:.3g} rad > {SLENDER_LIMIT:g} rad, where sin θ ≈ θ "
                       "errs by more than 1.5 %")
        if any(e.kind == "rest" for e in self.events):
            out.append("Zeno end: a podium's impact sequence was cut at rest_velocity")
        out.extend(f"numerics: {w}" for w in self.warnings)
        return out

    def summary(self) -> dict:
        """The JSON keys of DESIGN.md §3."""
        return {
            "model": self.model, "modes": self.modes,
            "theta_max": self.theta_max, "roof_displacement_max": self.roof_displacement_max,
            "base_shear_max": self.base_shear_max, "overturned": self.overturned,
            "overturning_time": self.overturning_time,
            "overturning": self.overturning, "overturning_bound": self.overturning_bound,
            "overturning_decided_by": self.overturning_decided_by, "tail_duration": self.tail_duration,
            "lifted_off": self.lifted_off, "lift_off_time": self.lift_off_time,
            "pivot_reaction_min": self.pivot_reaction_min, "lift_off_contact": self.lift_off_contact,
            "validity": self.validity,
            "uplifts": self.uplifts, "impacts": self.impacts,
            "energy_balance_error": self.energy_balance_error,
            "theta_overturning": self.hybrid.overturning_angle,
            "warnings": list(self.warnings),
            **({} if self.hybrid.system.gravity == "none" else {"gravity": self.hybrid.system.gravity}),
        }

    # -- notebooks and tables -----------------------------------------------------

    def _repr_html_(self) -> str:
        """The peaks and counts as a short table (Jupyter shows it for a Response)."""
        theta_ov = self.hybrid.overturning_angle
        over = f"yes, at {self.overturning_time:.4g} s" if self.overturned else "no"
        rows = [("θ_max [rad]", self.theta_max), ("θ_max / θ_ov", self.theta_max / theta_ov),
                ("roof displacement max [m]", self.roof_displacement_max),
                ("base shear max [N]", self.base_shear_max),
                ("uplifts / impacts", f"{self.uplifts} / {self.impacts}"), ("overturned", over),
                ("energy balance error", self.energy_balance_error)]
        rows += [("warning", w) for w in self.warnings]
        name = f" to {self.record.name}" if self.record.name else ""
        return html_table(rows, header=("quantity", "value"), caption=f"Response{name}: {self.model} model, "
                          f"{self.modes} mode{'s' * (self.modes > 1)}")

    def plot(self, title: str = ""):
        """θ(t), roof displacement and base shear with the rocking intervals shaded: a
        :class:`matplotlib.figure.Figure` (:func:`rockflex.plotting.response.response_figure`)."""
        # a result's plot forwards to plotting/ (docs/architecture.md)
        from .plotting.response import response_figure
        return response_figure(self, title)

    def _columns(self) -> dict:
        """Name → (values, long name, units) of the scalar time series."""
        return {
            "theta": (self.theta, "rocking angle θ", "rad"),
            "theta_dot": (self.theta_dot, "rocking velocity dθ/dt", "rad/s"),
            "roof_displacement": (self.roof_displacement, "roof displacement relative to the base", "m"),
            "base_shear": (self.base_shear, "base shear V_b", "N"),
            "overturning_moment": (self.overturning_moment, "overturning moment M_o", "N m"),
            "pivot": (self.pivot, "phase: 0 at rest, +1 right pivot, -1 left pivot", "1"),
            "ground_acceleration": (self.ground_acceleration, "ground acceleration", "m/s2"),
        }

    def to_dataframe(self):
        """The time series as a :class:`pandas.DataFrame` indexed by ``time`` [s] (record
        samples and event instants), one column per series of :meth:`to_xarray` except the
        floor displacements; ``df.attrs["units"]`` maps each column to its units."""
        import pandas as pd
        cols = self._columns()
        df = pd.DataFrame({k: v[0] for k, v in cols.items()}, index=pd.Index(self.time, name="time"))
        df.attrs["units"] = {k: v[2] for k, v in cols.items()}
        return df

    def to_xarray(self):
        """The time series as an :class:`xarray.Dataset` on dim ``time`` (and ``story`` for
        ``story_displacements``, 1..N from the base), each variable with ``long_name`` and
        ``units``; the peaks and counts of :meth:`summary` as attributes."""
        import xarray as xr
        data = {k: ("time", v[0], {"long_name": v[1], "units": v[2]}) for k, v in self._columns().items()}
        data["story_displacements"] = (("time", "story"), self.story_displacements,
                                       {"long_name": "floor displacements relative to the base",
                                        "units": "m"})
        n = self.story_displacements.shape[1]
        attrs = {k: (int(v) if isinstance(v, bool) else v) for k, v in self.summary().items()
                 if v is not None and k != "warnings"}
        attrs["record"] = self.record.name
        return xr.Dataset(data, coords={"time": ("time", self.time, {"units": "s"}),
                                        "story": np.arange(1, n + 1)}, attrs=attrs)


def model_modes(system: RockingSystem, model: str, modes) -> int:
    """The number of modal coordinates kept: all N for ``model="full"``, ``modes`` (default 1)
    for ``"surrogate"``; the one check of ``model``/``modes`` (InputError naming the field)."""
    if model not in MODELS:
        raise InputError("model", f"unknown model {model!r} (full, surrogate or surrogate-ma)")
    n = system.building.stories
    if model == "full":
        if modes is not None and system.check_modes(modes) != n:
            raise InputError("modes", f"the full model keeps all {n} modes; use model='surrogate' for fewer")
        return n
    return system.check_modes(1 if modes is None else modes)


def simulate(system: RockingSystem, record: Record, model: str = "surrogate", modes: int | None = None,
             scale: float = 1.0, *, series: bool = True, energy: bool = True,
             rest_velocity: float | None = None, gravity: str | None = None,
             overturning: str = overturning_rule.DEFAULT_RULE) -> Response:
    """Seismic response of a rocking system.

    Parameters
    ----------
    system : :class:`~rockflex.model.rocking.Foundation` or :class:`~rockflex.model.rocking.Podium`
    record : ground motion (time [s], acceleration [m/s²]), linear between samples
    model : "full" (all N modes, Eq 3 / Eq 20), "surrogate" (``modes`` modes, Eq 12 /
        Eq 23; default 1, the paper's 2DOF) or "surrogate-ma" (the same dynamics, with the
        truncated modes' quasi-static response added to the displacements and the base
        shear: :mod:`rockflex.model.residual`)
    modes : retained modes k (1 ≤ k ≤ N)
    scale : factor on the record (≥ 0)
    series : keep the time series (peaks are always kept)
    energy : evaluate the energy balance (closed-form work integrals over each exact step)
    rest_velocity : podium end-of-Zeno threshold [rad/s] (default
        :data:`~rockflex.model.hybrid.ZENO_FRACTION` · θ_ov · √(−p²))
    gravity : "none" (the paper's equations) or "p-delta" (with the linear gravity terms,
        :mod:`rockflex.model.gravity`); default: the system's own ``gravity``
    overturning : "free-motion" (default: past θ_ov, decided in the free motion after the
        record) or "threshold" (stop at the first |θ| = θ_ov); :mod:`rockflex.model.overturning`
    """
    if not isinstance(record, Record):
        raise InputError("record", "must be a rockflex Record (see rockflex.read_record)")
    k = model_modes(system, model, modes)
    overturning_rule.check_rule(overturning)
    if gravity is not None:
        system = with_gravity(system, gravity)
    if scale != 1.0:
        record = record.scaled(scale)
    hs = model_system(system, model, k, rest_velocity=rest_velocity)
    return run_hybrid(hs, record, model=model, series=series, energy=energy, overturning=overturning)


def model_system(system: RockingSystem, model: str, modes: int | None = None, **kw) -> HybridSystem:
    """The :class:`~rockflex.model.hybrid.HybridSystem` of ``model`` ("full", "surrogate" or
    "surrogate-ma": a :class:`~rockflex.model.residual.ModeAccelerationSystem`) with its
    modes (:func:`model_modes`); ``kw`` to the system (``rest_velocity``)."""
    kind = ModeAccelerationSystem if model == "surrogate-ma" else HybridSystem
    return kind(system, model_modes(system, model, modes), **kw)


def run_hybrid(hs: HybridSystem, record: Record, *, model: str = "surrogate", series: bool = True,
               energy: bool = True, scale: float = 1.0, warn: bool = True,
               overturning: str = overturning_rule.DEFAULT_RULE, first=None) -> Response:
    """Run the integrator on a prepared :class:`HybridSystem` (sweeps reuse one).

    ``scale`` multiplies the record's acceleration (not validated here: sweeps pass
    checked factors); ``warn=False`` keeps numerical warnings in the result only;
    ``overturning`` the rule (:mod:`rockflex.model.overturning`): under "free-motion"
    zero input is appended after the record until the free motion is decided."""
    rule = overturning_rule.check_rule(overturning)
    notes = list(hs.notes)
    t = np.ascontiguousarray(record.time, dtype=float)
    a = np.ascontiguousarray(record.acceleration, dtype=float)
    if scale != 1.0:
        a = a * scale
    h0 = nominal_step_length(t)
    theta_bound = overturning_rule.bound(hs, rule)
    lift = contact_model.lift_off_acceleration(hs.system)
    tail, decided_by = 0.0, None
    # ``first``: the record's run already made (a sweep's batch, continued here by its tail);
    # a series kept under the free-motion rule has room for its first tail (no copy to join it)
    spare = _tail_samples(overturning_rule.first_tail(hs), h0) if series and rule == "free-motion" else 0
    out = _integrate(hs, t, a, h0, series, energy, theta_bound, lift, spare=spare) if first is None else first
    if rule == "free-motion":
        out, record, t, tail, decided_by = _free_motion_tail(hs, record, t, a, h0, series, energy,
                                                             theta_bound, lift, out, notes)
    outcome, buf = out
    n_ev, done, overturned = outcome.n_events, outcome.n_samples, outcome.overturned
    peaks, counts, x_end = buf.peaks, buf.counts, buf.state
    w_in, w_d, loss, w_gross = (float(buf.work[i])
                                for i in (WORK_INPUT, WORK_DAMPING, WORK_IMPACT_LOSS, WORK_GROSS))
    reaction_min, governing, lift_time = _lift_off(hs, peaks)
    if warn:
        for msg in notes:
            warnings.warn(msg, NumericalWarning, stacklevel=3)
        if lift_time is not None:
            warnings.warn(f"lift-off: the {governing} contact's reaction fell to "
                          f"{reaction_min:.3g} of its weight (first below zero at t = "
                          f"{lift_time:.4g} s); the model holds the pivot down there", LiftOffWarning,
                          stacklevel=3)
    ys, ph = buf.series, buf.series_pivot
    ev_t, ev_k, ev_p, ev_x = buf.events
    t_ov = float(ev_t[n_ev - 1]) if overturned else None
    if decided_by is not None:
        overturned, t_ov = True, float(t[done - 1])
    elif overturned:
        decided_by = "threshold" if rule == "threshold" else "bound"
    energy_terms = err = None
    if energy:
        kin, pot = hs.kinetic_energy(x_end), hs.potential_energy(x_end)
        energy_terms = {"input_work": w_in, "kinetic": kin, "potential": pot, "damping": w_d,
                        "impact_loss": loss}
        residual = kin + pot + w_d + loss - w_in
        # scale: the gross work Σ_steps |∫P_in dt| (≥ |W_in|; never ~0 while anything moved)
        scale = max(w_gross, abs(w_in), kin + abs(pot) + w_d + abs(loss), 1e-300)
        err = abs(residual) / scale
        energy_terms["gross_input_work"] = w_gross
        energy_terms["residual"] = residual
    sers = (ys, ph, ev_t[:n_ev], ev_x[:n_ev], ev_p[:n_ev], done) if series else None
    return Response(model=model, modes=hs.modes, theta_max=float(peaks[PEAK_THETA]),
                    roof_displacement_max=float(peaks[PEAK_ROOF]), base_shear_max=float(peaks[PEAK_SHEAR]),
                    overturned=bool(overturned), overturning_time=t_ov, uplifts=int(counts[COUNT_UPLIFTS]),
                    impacts=int(counts[COUNT_IMPACTS]), _events=(ev_t[:n_ev], ev_k[:n_ev], ev_p[:n_ev]),
                    energy_balance_error=err,
                    energy=energy_terms, warnings=notes, hybrid=hs, record=record, _series=sers,
                    overturning=rule, overturning_bound=theta_bound, overturning_decided_by=decided_by,
                    tail_duration=tail, lifted_off=lift_time is not None, lift_off_time=lift_time,
                    pivot_reaction_min=reaction_min, lift_off_contact=governing)


def _lift_off(hs: HybridSystem, peaks) -> tuple[float, str, float | None]:
    """From a run's peaks: the least contact reaction over its weight, the contact that
    governs it, and the first time it fell below zero [s] (None: it never did)."""
    reactions = contact_model.reactions(hs.system, float(peaks[PEAK_REACTION]))
    governing = min(reactions, key=reactions.get)
    lift_time = float(peaks[PEAK_LIFT_OFF_TIME]) if peaks[PEAK_LIFT_OFF_TIME] >= 0.0 else None
    return reactions[governing], governing, lift_time


def nominal_step_length(t: np.ndarray) -> float:
    """The nominal step [s] of a record's times: its mean step when even, else its most
    common one."""
    h0 = (t[-1] - t[0]) / (t.size - 1)               # the nominal step of an even record
    if abs((t[1] - t[0]) - h0) > 1e-9 * h0:          # an uneven one: its most common step
        h0 = float(np.median(np.diff(t)))
    return h0


class Peaks(NamedTuple):
    """The peaks and counts of one run without its series or energy (a sweep's unit);
    the fields of :class:`Response` of the same names."""

    theta_max: float
    roof_displacement_max: float
    base_shear_max: float
    overturned: bool
    overturning_time: float | None
    uplifts: int
    impacts: int
    warned: bool
    lifted_off: bool
    pivot_reaction_min: float

    @classmethod
    def of(cls, r: Response) -> "Peaks":
        return cls(r.theta_max, r.roof_displacement_max, r.base_shear_max, r.overturned, r.overturning_time,
                   r.uplifts, r.impacts, bool(r.warnings), r.lifted_off, r.pivot_reaction_min)


class RecordBatch:
    """Records laid end to end for the compiled batch, as :func:`run_records` runs them:
    grouped by nominal step, each group's times and (factored) accelerations in one array.
    Prepared once and run on many systems (a sweep's chunk runs every system on the same
    records): laying 44 records of 3,000 samples end to end costs about what a 2DOF
    system's own set-up does.

    records : Records; factors : (R,) the factor on each record's acceleration (default 1)."""

    def __init__(self, records, factors=None):
        self.records = list(records)
        R = len(self.records)
        self.factors = np.ones(R) if factors is None else np.asarray(factors, dtype=float)
        groups: dict = {}
        for i, rec in enumerate(self.records):
            groups.setdefault(nominal_step_length(np.asarray(rec.time, dtype=float)), []).append(i)
        self.groups = []                # (h0, members, time, accel, starts, longest record)
        for h0, members in groups.items():
            times = [np.ascontiguousarray(self.records[i].time, dtype=float) for i in members]
            accels = [np.ascontiguousarray(self.records[i].acceleration, dtype=float) for i in members]
            accels = [a * self.factors[i] if self.factors[i] != 1.0 else a for a, i in zip(accels, members)]
            starts = np.cumsum([0] + [t.size for t in times])
            self.groups.append((h0, np.asarray(members), np.concatenate(times), np.concatenate(accels),
                                starts, max(t.size for t in times)))

    def __len__(self) -> int:
        return len(self.records)


def rest_key(hs: HybridSystem, h0: float) -> bytes | None:
    """What the rest phase's nominal steps of length h0 [s] read
    (:func:`~rockflex.engine.shared.rest_prefix`): systems with equal keys share their motion
    from rest until the first uplift. None for a rest phase advanced by matrix exponentials
    (it has no nominal step). Computed once per system and h0, as its steps are."""
    keys = _REST_KEYS.setdefault(hs, {})
    if h0 not in keys:
        phases = hs.kernel_arrays()
        if phases.Z_rest.shape[0] > 0:
            keys[h0] = None
        else:
            step, m = step_coefficients(hs, h0, False), phases.sizes[REST]
            parts = [np.float64(step.h)] + [c[REST, :m] for c in (step.E, step.C0, step.C1, step.CC)] + \
                [phases.outputs[REST, r, :m] for r in (OUT_MO, OUT_ROOF, OUT_SHEAR)] + \
                [phases.mo_rate_row[REST, :m]]
            keys[h0] = b"".join(np.ascontiguousarray(a).tobytes() for a in parts)
    return keys[h0]


_REST_KEYS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()   # HybridSystem → {h0: rest_key}


class SharedRest:
    """The rest phase's motion from rest under every record of a :class:`RecordBatch`,
    computed once for the systems that share it (equal :func:`rest_key`; a sweep's systems
    that differ only in their base): per nominal-step group of the batch the state and the
    four outputs at every sample and the steps taken (:func:`~rockflex.engine.shared.rest_prefix`).
    :func:`run_records` given it runs each system from where its own guard leaves that
    motion, with the numbers of a run of its own.

    ``reuse``: a SharedRest no longer needed, whose arrays this one takes over (a fresh
    array's pages are mapped at its first write: for the full model's states on a
    sweep's batch, as long as the steps themselves)."""

    def __init__(self, hs: HybridSystem, batch: RecordBatch, reuse: SharedRest | None = None):
        from .engine.shared import rest_prefix
        phases = hs.kernel_arrays()
        m = phases.sizes[REST]
        spare = list(reuse._arrays) if reuse is not None else []
        self.batch, self.keys, self.groups, self._arrays = batch, [], [], []
        for h0, _idx, time, accel, starts, _longest in batch.groups:
            key = rest_key(hs, h0)
            self.keys.append(key)
            if key is None:
                self.groups.append(None)
                continue
            step = step_coefficients(hs, h0, False)
            store = _take(spare, time.size * (2 * m + 4))
            self._arrays.append(store)
            series = store[:time.size * 2 * m].reshape(time.size, 2 * m)
            outputs = store[time.size * 2 * m:time.size * (2 * m + 4)].reshape(time.size, 4)
            limits = np.zeros(starts.size - 1, np.int64)
            rows = phases.outputs[REST, :, :m]
            rest_prefix(time, accel, starts, step.E[REST, :m], step.C0[REST, :m], step.C1[REST, :m],
                        step.CC[REST, :m], rows[OUT_MO], phases.mo_rate_row[REST, :m], rows[OUT_ROOF],
                        rows[OUT_SHEAR], step.h, series, outputs, limits, np.zeros(2 * m), np.zeros(2 * m))
            self.groups.append((series, outputs, limits))

    def prefix(self, hs: HybridSystem, g: int):
        """(series, outputs, limits) of group g of the batch for ``hs``, or None when ``hs``
        does not share this rest phase."""
        if self.groups[g] is None or rest_key(hs, self.batch.groups[g][0]) != self.keys[g]:
            return None
        return self.groups[g]


def _take(spare: list, size: int) -> np.ndarray:
    """An array of at least ``size`` floats: the first of ``spare`` that is large enough
    (taken out of it), else a new one."""
    for i, a in enumerate(spare):
        if a.size >= size:
            return spare.pop(i)
    return np.empty(size)


_NO_PREFIX = (np.zeros((0, 0)), np.zeros((0, 4)), np.zeros(0, np.int64))


def run_records(hs: HybridSystem, records, factors=None, *,
                overturning: str = overturning_rule.DEFAULT_RULE,
                shared: SharedRest | None = None) -> dict[str, np.ndarray]:
    """The peaks of ``records`` (each times its entry of ``factors``, default 1; or a
    :class:`RecordBatch` of them, prepared once for many systems) on one prepared system:
    ``{field of Peaks: (R,) array}`` (``overturning_time`` NaN where None),
    what ``Peaks.of(run_hybrid(hs, r.scaled(f), series=False, energy=False, warn=False))``
    gives record by record, bit for bit, at a fraction of its cost (a sweep's path).

    The records of one nominal step run in one compiled call
    (:func:`rockflex.engine.batch.run_batch`); a run that the free-motion rule leaves
    undecided at the record's end is continued from there by its tail of zero input, and
    one that overflows its event slots is run again alone, by :func:`run_hybrid`. With
    ``shared`` (a :class:`SharedRest` of the same RecordBatch) a system that shares its rest
    phase starts each record from where it leaves that motion: the same numbers, bit for bit."""
    from .engine.batch import (
        OUTCOME_EVENTS,
        OUTCOME_FIELDS,
        OUTCOME_OVERTURNED,
        OUTCOME_PIVOT,
        OUTCOME_SAMPLES,
        OUTCOME_STATUS,
        run_batch,
    )
    rule = overturning_rule.check_rule(overturning)
    if isinstance(records, RecordBatch) and factors is not None:
        raise InputError("factors", "a RecordBatch holds its own factors: give them to RecordBatch")
    batch = records if isinstance(records, RecordBatch) else RecordBatch(records, factors)
    if shared is not None and shared.batch is not batch:
        raise InputError("shared", "must be the SharedRest of the same RecordBatch")
    out = {name: np.zeros(len(batch), dtype=dtype) for name, dtype in PEAK_FIELDS.items()}
    alone = []                                      # (index, first part or None): run by run_hybrid
    phases = hs.kernel_arrays()
    theta_bound = overturning_rule.bound(hs, rule)
    contact = contact_record(hs, theta_bound, contact_model.lift_off_acceleration(hs.system))
    inertia = inertia_record(hs)
    for g, (h0, idx, time, accel, starts, longest) in enumerate(batch.groups):
        prefix = (shared.prefix(hs, g) if shared is not None else None) or _NO_PREFIX
        buf = empty_buffers(1, phases.lam.shape[1], hs.state_size, 1024 + longest // 4, False, False,
                            dense_size(phases))
        R = idx.size
        peaks, counts = np.zeros((R, 5)), np.zeros((R, 3), np.int64)
        states, ends = np.zeros((R, hs.state_size)), np.zeros((R, phases.lam.shape[1]), complex)
        outcomes, last = np.zeros((R, OUTCOME_FIELDS), np.int64), np.zeros(R)
        run_batch(time, accel, starts, phases, contact, inertia, step_coefficients(hs, h0, False), buf, peaks,
                  counts, states, ends, outcomes, last, *prefix)
        overturned = outcomes[:, OUTCOME_OVERTURNED] != 0
        out["theta_max"][idx] = peaks[:, PEAK_THETA]
        out["roof_displacement_max"][idx] = peaks[:, PEAK_ROOF]
        out["base_shear_max"][idx] = peaks[:, PEAK_SHEAR]
        out["overturned"][idx] = overturned
        out["overturning_time"][idx] = np.where(overturned & (outcomes[:, OUTCOME_EVENTS] > 0), last, np.nan)
        out["uplifts"][idx] = counts[:, COUNT_UPLIFTS]
        out["impacts"][idx] = counts[:, COUNT_IMPACTS]
        out["warned"][idx] = bool(hs.notes)
        out["lifted_off"][idx] = peaks[:, PEAK_LIFT_OFF_TIME] >= 0.0
        reactions = contact_model.reactions(hs.system, peaks[:, PEAK_REACTION])    # the least of them
        out["pivot_reaction_min"][idx] = np.min(list(reactions.values()), axis=0)
        decided = overturned | (overturning_rule.surely_safe(hs, states) if rule == "free-motion" else True)
        for r in np.flatnonzero(~decided | (outcomes[:, OUTCOME_STATUS] != OK)):
            if outcomes[r, OUTCOME_STATUS] != OK:
                alone.append((idx[r], None))
            elif overturning_rule.free_motion(hs, states[r])[0] != overturning_rule.SAFE:
                alone.append((idx[r], _batch_run(buf, peaks[r], counts[r], states[r], ends[r],
                                                 int(outcomes[r, OUTCOME_SAMPLES]),
                                                 float(outcomes[r, OUTCOME_PIVOT]))))
    for i, first in alone:                          # undecided runs, with their tails; overflows
        f = batch.factors[i]
        rec = batch.records[i] if f == 1.0 else batch.records[i].scaled(f)
        pk = Peaks.of(run_hybrid(hs, rec, series=False, energy=False, warn=False, overturning=rule,
                                 first=first))
        for name in PEAK_FIELDS:
            value = getattr(pk, name)
            out[name][i] = np.nan if value is None else value
    return out


PEAK_FIELDS = dict(zip(Peaks._fields, (np.float64, np.float64, np.float64, np.bool_, np.float64, np.int32,
                                        np.int32, np.bool_, np.bool_, np.float64)))
"""The fields of :class:`Peaks` and the dtypes :func:`run_records` gives them (a sweep's
per-analysis results)."""


def _batch_run(buf, peaks, counts, state, end, samples, pivot):
    """A batch's run of a record that did not overturn as :func:`_integrate` returns one
    (its events dropped: a batch keeps none), to be continued by a tail."""
    ws = new_workspace(end.size, buf.state.size, buf.workspace.dense.shape[1], y=end.copy())
    events = type(buf.events)(*(np.zeros((0,) + f.shape[1:], f.dtype) for f in buf.events))
    run = buf._replace(events=events, state=state.copy(), peaks=peaks.copy(), counts=counts.copy(),
                       work=np.zeros_like(buf.work), workspace=ws)
    return Outcome(OK, 0, samples, False, pivot), run


def _free_motion_tail(hs, record, t, a, h0, series, energy, theta_bound, lift, out, notes):
    """The free-motion rule after a run: append zero input (doubling tails) until the free
    motion is decided (:func:`rockflex.model.overturning.free_motion`). Each piece of tail
    continues the run from where the last one ended (its state in the phase's eigenbasis
    and its pivot), so the record is integrated once. Returns the outputs of the whole
    run, the record and times with the tail, its length [s] and what decided an
    overturning ("free motion", or None: the bound, or not overturned)."""
    tail, decided_by = 0.0, None
    tail_next = overturning_rule.first_tail(hs)
    parts = [out]
    done = 0                                             # tail samples appended so far
    inside = 0                                           # tail pieces written into the run's own series
    for attempt in range(overturning_rule.TAIL_DOUBLINGS + 2):
        outcome, buf = parts[-1]
        if outcome.overturned:                           # |θ| reached the bound
            break
        verdict, sign = overturning_rule.free_motion(hs, buf.state)
        if verdict == overturning_rule.SAFE:
            break
        if verdict == overturning_rule.OVERTURNS:
            decided_by = "free motion"
            break
        if attempt == overturning_rule.TAIL_DOUBLINGS + 1:
            decided_by = "free motion" if sign > 0 else None
            notes.append(f"overturning: the free motion after a {tail:g} s tail of zero input is still "
                         f"undecided; decided by the sign of its unstable coordinate ({sign:+d})")
            break
        tail = tail_next
        tail_next *= 2.0
        total = _tail_samples(tail, h0)
        piece_t = t[-1] + np.arange(done, total + 1) * h0    # from the last sample done
        piece_a = np.zeros(piece_t.size)
        piece_a[0] = a[-1] if done == 0 else 0.0
        # into the run's own series where it fits (only the first: each tail is longer)
        own, row, into = parts[0][1], t.size - 1 + done, None   # row: the piece's first sample's
        if series and row + piece_t.size <= own.series.shape[0]:
            into = (own.series[row:row + piece_t.size], own.series_pivot[row:row + piece_t.size])
            inside += 1
        parts.append(_integrate(hs, piece_t, piece_a, h0, series, energy, theta_bound, lift,
                                start=(buf.workspace.y, outcome.pivot), into=into))
        done = total
    if tail > 0.0:
        tt = np.concatenate([t, t[-1] + np.arange(1, done + 1) * h0])
        record = Record(tt, np.concatenate([np.asarray(record.acceleration), np.zeros(done)]),
                        name=record.name, event=record.event, station=record.station)
        t = tt
        out = _joined(parts, inside)
    return out, record, t, tail, decided_by


def _tail_samples(tail, h0):
    """The samples a tail of zero input ``tail`` [s] long adds to a record of step h0 (a kept
    series has room for the first tail's, :func:`run_hybrid`)."""
    return int(math.ceil(tail / h0))


def _joined(parts, inside=0):
    """One run's outputs from a run and the pieces that continued it (each starting at the
    last sample of the one before): peaks over all, counts and work summed, the events and
    series end to end, the last piece's state and outcome. The first ``inside`` pieces wrote
    their series into the run's own, past its samples (each piece's first sample over the
    last of the one before, the same state): only the pieces after them are copied on."""
    outcomes, bufs = zip(*parts)
    first, last = bufs[0], bufs[-1]
    peaks = np.array([b.peaks for b in bufs])
    lifted = peaks[:, PEAK_LIFT_OFF_TIME][peaks[:, PEAK_LIFT_OFF_TIME] >= 0.0]
    joined_peaks = peaks.max(axis=0)
    joined_peaks[PEAK_REACTION] = peaks[:, PEAK_REACTION].min()
    joined_peaks[PEAK_LIFT_OFF_TIME] = lifted[0] if lifted.size else -1.0
    ev = [(b.events, o.n_events) for b, o in zip(bufs, outcomes)]
    events = type(first.events)(*(np.concatenate([getattr(e, f)[:n] for e, n in ev])
                                  for f in first.events._fields))
    n_samples = outcomes[0].n_samples + sum(o.n_samples - 1 for o in outcomes[1:])
    if first.store and inside < len(parts) - 1:
        n_in = outcomes[0].n_samples + sum(o.n_samples - 1 for o in outcomes[1:1 + inside])
        rest = list(zip(outcomes[1 + inside:], bufs[1 + inside:]))
        series = np.concatenate([first.series[:n_in]] + [b.series[1:o.n_samples] for o, b in rest])
        pivots = np.concatenate([first.series_pivot[:n_in]]
                                + [b.series_pivot[1:o.n_samples] for o, b in rest])
    else:
        series, pivots = first.series, first.series_pivot
    buf = last._replace(series=series, series_pivot=pivots, events=events, peaks=joined_peaks,
                        counts=sum(b.counts for b in bufs), work=sum(b.work for b in bufs))
    return outcomes[-1]._replace(n_events=sum(o.n_events for o in outcomes), n_samples=n_samples), buf


def _integrate(hs: HybridSystem, t, a, h0, series, energy, theta_bound, lift_accel, start=None, spare=0,
               into=None):
    """One call of the compiled integrator (repeated with more room for events if they
    overflow): its :class:`~rockflex.engine.records.Outcome` and the
    :class:`~rockflex.engine.records.Buffers` it filled; ``start``: ``(y, pivot)`` to continue
    a run from (its state in the eigenbasis of the phase of ``pivot``), None from rest. A kept
    series has ``spare`` rows past the record's samples, or is written into ``into``
    (``(states, pivots)``, rows of another run's series: a tail that continues it)."""
    phases = hs.kernel_arrays()
    contact, inertia = contact_record(hs, theta_bound, lift_accel), inertia_record(hs)
    step = step_coefficients(hs, h0, energy)
    cap = 1024 + t.size // 4              # events; grown (and the run repeated) if too few
    while True:
        buf = empty_buffers(t.size + spare if into is None else 1, phases.lam.shape[1], hs.state_size, cap,
                            bool(series), bool(energy), dense_size(phases))
        if into is not None:
            buf = buf._replace(series=into[0], series_pivot=into[1])
        if start is not None:
            buf.workspace.y[:] = start[0]
            buf = buf._replace(start_pivot=float(start[1]))
        out = kernel.run(t, a, phases, contact, inertia, step, buf)
        if out.status == Status.OK:
            return out, buf
        cap *= 4
