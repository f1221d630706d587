"""Time-history response of a rocking system to a ground motion.

:func:`simulate` builds the :class:`~rockflex.hybrid.HybridSystem` of the requested
model (full: all N modes; surrogate: ``modes`` modes, default 1 — the paper's 2DOF),
runs the one compiled integrator of :mod:`rockflex.integrator` and wraps what it
returns in a :class:`Response`.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .engine import coefficients
from .engine import kernel as integrator
from .errors import InputError
from .model.ground_motion import Record
from .model.hybrid import ROCK, HybridSystem
from .model.rocking import RockingSystem

MODELS = ("full", "surrogate")


class NumericalWarning(UserWarning):
    """A numerical concern about a run (e.g. an ill-conditioned eigenbasis); also kept
    in :attr:`Response.warnings`."""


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
    uplifts, impacts : event counts
    events : list of :class:`Event`
    energy_balance_error : relative error of input work = kinetic + strain + gravity +
        damping + impact losses, relative to the gross input work ∫|P_in| dt (None when
        ``energy=False``)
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

    @cached_property
    def events(self) -> list:
        """The events of the run, in order: a list of :class:`Event`."""
        t, k, p = self._events
        return [Event(float(t[i]), integrator.EVENT_NAMES[k[i]], int(p[i])) for i in range(len(t))]

    # -- time series --------------------------------------------------------------

    @cached_property
    def _states(self):
        """Times (samples and event instants, sorted) and the real state x at each, the
        pivot, and the ground acceleration."""
        if self._series is None:
            raise InputError("series", "this run kept no time series (series=False)")
        y, phase, ev_t, ev_state, ev_pivot, n_done = self._series
        V = self.hybrid.kernel_arrays()[1]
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
        """(T, N) floor displacements u_s relative to the base [m], rebuilt from the kept modes."""
        return self.q @ self.hybrid.shapes.T

    @property
    def roof_displacement(self) -> np.ndarray:
        return self.q @ self.hybrid.roof_row

    @property
    def modal_base_shears(self) -> np.ndarray:
        """(T, k) ``V_b,n = ω_n² m*_n D_n = ω_n² L^h_n q_n`` [N]."""
        return self.q * self.hybrid.shear_row

    @property
    def base_shear(self) -> np.ndarray:
        """(T,) ``V_b = ιᵀ k_s u_s`` [N]."""
        return self.modal_base_shears.sum(axis=1)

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

    def summary(self) -> dict:
        """The JSON keys of DESIGN.md §3."""
        return {
            "model": self.model, "modes": self.modes,
            "theta_max": self.theta_max, "roof_displacement_max": self.roof_displacement_max,
            "base_shear_max": self.base_shear_max, "overturned": self.overturned,
            "overturning_time": self.overturning_time,
            "uplifts": self.uplifts, "impacts": self.impacts,
            "energy_balance_error": self.energy_balance_error,
            "theta_overturning": self.hybrid.system.overturning_angle,
            "warnings": list(self.warnings),
        }


def model_modes(system: RockingSystem, model: str, modes) -> int:
    """The number of modal coordinates kept: all N for ``model="full"``, ``modes`` (default 1)
    for ``"surrogate"``; the one check of ``model``/``modes`` (InputError naming the field)."""
    if model not in MODELS:
        raise InputError("model", f"unknown model {model!r} (full or surrogate)")
    n = system.building.stories
    if model == "full":
        if modes is not None and system.check_modes(modes) != n:
            raise InputError("modes", f"the full model keeps all {n} modes; use model='surrogate' for fewer")
        return n
    return system.check_modes(1 if modes is None else modes)


def simulate(system: RockingSystem, record: Record, model: str = "surrogate", modes: int | None = None,
             scale: float = 1.0, *, series: bool = True, energy: bool = True,
             rest_velocity: float | None = None) -> Response:
    """Seismic response of a rocking system.

    Parameters
    ----------
    system : :class:`~rockflex.rocking.Foundation` or :class:`~rockflex.rocking.Podium`
    record : ground motion (time [s], acceleration [m/s²]), linear between samples
    model : "full" (all N modes, Eq 3 / Eq 20) or "surrogate" (``modes`` modes, Eq 12 /
        Eq 23; default 1, the paper's 2DOF)
    modes : retained modes k (1 ≤ k ≤ N)
    scale : factor on the record (≥ 0)
    series : keep the time series (peaks are always kept)
    energy : evaluate the energy balance (Gauss quadrature on the exact solution)
    rest_velocity : podium end-of-Zeno threshold [rad/s] (default
        :data:`~rockflex.hybrid.ZENO_FRACTION` · θ_ov · √(−p²))
    """
    if not isinstance(record, Record):
        raise InputError("record", "must be a rockflex Record (see rockflex.read_record)")
    k = model_modes(system, model, modes)
    if scale != 1.0:
        record = record.scaled(scale)
    hs = HybridSystem(system, k, rest_velocity=rest_velocity)
    return run_hybrid(hs, record, model=model, series=series, energy=energy)


def run_hybrid(hs: HybridSystem, record: Record, *, model: str = "surrogate", series: bool = True,
               energy: bool = True, scale: float = 1.0, warn: bool = True) -> Response:
    """Run the integrator on a prepared :class:`HybridSystem` (sweeps reuse one).

    ``scale`` multiplies the record's acceleration (not validated here: sweeps pass
    checked factors); ``warn=False`` keeps numerical warnings in the result only."""
    notes = list(hs.notes)
    if warn:
        for msg in notes:
            warnings.warn(msg, NumericalWarning, stacklevel=3)
    lam, V, W, beta, gam, outputs, mo_rate_row, mo_rate_beta, sizes, Z_rest, Z_rock = hs.kernel_arrays()
    t = np.ascontiguousarray(record.time, dtype=float)
    a = np.ascontiguousarray(record.acceleration, dtype=float)
    if scale != 1.0:
        a = a * scale
    h0 = (t[-1] - t[0]) / (t.size - 1)               # the nominal step of an even record
    if abs((t[1] - t[0]) - h0) > 1e-9 * h0:          # an uneven one: its most common step
        h0 = float(np.median(np.diff(t)))
    step = coefficients.step_coefficients(hs, h0, energy)
    n = hs.state_size
    nsamp = t.size
    cap = 1024 + nsamp // 4               # events; grown (and the run repeated) if too few
    while True:
        ys = np.zeros((nsamp if series else 1, lam.shape[1]), complex)
        ph = np.zeros(nsamp if series else 1)
        ev_t, ev_k, ev_p = np.zeros(cap), np.zeros(cap, np.int64), np.zeros(cap)
        ev_x = np.zeros((cap if series else 1, n))
        status, n_ev, done, peaks, counts, overturned, w_in, w_d, loss, w_gross, x_end = integrator.run(
            t, a, lam, V, W, beta, gam, outputs, mo_rate_row, mo_rate_beta, sizes, Z_rest, Z_rock,
            hs.mo_ground, hs.resisting_moment, hs.overturning_angle, hs.modes, hs.impact,
            hs.restitution, hs.lever, hs.rest_velocity, hs.M, hs.damping_diag, h0, *step,
            series, energy, ys, ph, ev_t, ev_k, ev_p, ev_x, coefficients.GAUSS_NODES,
            coefficients.GAUSS_WEIGHTS)
        if status == integrator.OK:
            break
        cap *= 4
    t_ov = float(ev_t[n_ev - 1]) if overturned else None
    energy_terms = err = None
    if energy:
        kin, pot = hs.kinetic_energy(x_end), hs.potential_energy(x_end)
        energy_terms = {"input_work": w_in, "kinetic": kin, "potential": pot, "damping": w_d,
                        "impact_loss": loss}
        residual = kin + pot + w_d + loss - w_in
        # scale: the gross work ∫|P_in|dt (≥ |W_in|; never ~0 while anything moved)
        scale = max(w_gross, abs(w_in), kin + abs(pot) + w_d + abs(loss), 1e-300)
        err = abs(residual) / scale
        energy_terms["gross_input_work"] = w_gross
        energy_terms["residual"] = residual
    sers = (ys, ph, ev_t[:n_ev], ev_x[:n_ev], ev_p[:n_ev], done) if series else None
    return Response(model=model, modes=hs.modes, theta_max=float(peaks[0]),
                    roof_displacement_max=float(peaks[1]), base_shear_max=float(peaks[2]),
                    overturned=bool(overturned), overturning_time=t_ov, uplifts=int(counts[0]),
                    impacts=int(counts[1]), _events=(ev_t[:n_ev], ev_k[:n_ev], ev_p[:n_ev]),
                    energy_balance_error=err,
                    energy=energy_terms, warnings=notes, hybrid=hs, record=record, _series=sers)
