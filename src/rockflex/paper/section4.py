"""Paper §4 — influence of the higher modes on the total response (Figs 5–8) and the
Yim–Chopra estimate of the peak base shear.

Setups (presets, DESIGN.md §1 note 10): a 10-story shear building, ``T_1`` = 1 s, 3 m
stories of 1e5 kg, ζ = 5 %,

- ``section4-foundation``: on a rocking foundation, ``h*_1/B`` = 5, massless base;
- ``section4-podium``: on a rocking podium of 4 columns, ``H`` = 10 m, ``H/B`` = 5,
  cap beam of one floor mass, ``γ`` = 10.

For each record, both systems run as the full model (all 10 modes, Eq 3 / Eq 20) and as
the 2DOF surrogate (one mode, Eq 12 / Eq 23). The modal coordinates of the full model
are compared with the classical fixed-base SDOF responses (Figs 5, 6): mode n has
``q_n = Γ_n D_n`` with ``D̈_n + 2ζω_n Ḋ_n + ω_n² D_n = −ü_g``, integrated exactly on the
record's samples (first-order hold, :func:`scipy.signal.lsim`); ``q_n`` is drawn with the
mode shape scaled to 1 at the roof, so it is the mode's share of the roof displacement
[m]. Figs 7 (podium) and 8 (foundation) show, under Northridge, the total base shear and
the running sums of the modal base shears ``V_b,n = ω_n² m*_n D_n`` beside the critical
base shears ``V_c = M_θ g B/(2H)`` (podium) and ``V*_c,1 = m_t g B/h*_1`` (foundation).

The Yim–Chopra estimate of the peak base shear: the 2DOF surrogate's peak, its SRSS
with the higher-mode fixed-base SDOF peaks ``max|ω_n² m*_n D_n^SDOF|`` (n = 2 alone, and
n = 2…N), and the peak of the time-history sum of the 2DOF base shear and the higher-mode
SDOF base shears, against the full model.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.linalg
import scipy.signal

from ..constants import G
from ..io.records import Record
from ..io.systems import load_system
from ..model.first_order_hold import augmented_exponential
from ..model.rocking import Foundation
from ..model.uplifted import secular_roots, secular_weights, uplifted_modes
from ..simulate import simulate

PRESETS = {"foundation": "section4-foundation", "podium": "section4-podium"}
BASES = ("foundation", "podium")
RECORDS = (("el_centro", "El Centro"), ("northridge", "Northridge"))
PAPER_SETUP = {
    "foundation": {"p2": -0.45, "aspect_ratio": 5.0, "resisting_over_inertia": 0.1},
    "podium": {"p2": -0.47, "aspect_ratio": 5.0, "resisting_over_inertia": 0.09},
}
"""The paper's §4 numbers: p² [s⁻²], h*_1/B or H/B, m_t g B/I_θ or M_θ g B/I_θ,p [s⁻²]."""
PARTIAL_SUMS = (1, 2, 3)
"""Running sums of the modal base shears drawn in Figs 7 and 8 (and the total)."""
ZOOM_HALF_WIDTH = 3.0
"""Half width [s] of the zoom window around the peak base shear in Figs 7 and 8."""

_MN = 1e-6


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


# ---- the classical SDOF responses ----------------------------------------------------

def sdof_displacements(record: Record, omegas, zeta: float) -> np.ndarray:
    """Exact fixed-base responses ``D_n(t)`` [m] at the record's samples, one column per
    frequency: ``D̈ + 2ζω Ḋ + ω² D = −ü_g`` from rest, ``ü_g`` linear between samples.

    Parameters
    ----------
    record : ground motion (time [s], acceleration [m/s²])
    omegas : (k,) circular frequencies [rad/s]
    zeta : damping ratio

    Returns
    -------
    (T, k) array, T = record.npts
    """
    w = np.atleast_1d(np.asarray(omegas, float))
    k = w.size
    A = np.zeros((2 * k, 2 * k))
    B = np.zeros((2 * k, 1))
    for i, om in enumerate(w):
        A[2 * i, 2 * i + 1] = 1.0
        A[2 * i + 1, 2 * i] = -om**2
        A[2 * i + 1, 2 * i + 1] = -2.0 * zeta * om
        B[2 * i + 1, 0] = 1.0
    C = np.zeros((k, 2 * k))
    C[np.arange(k), 2 * np.arange(k)] = 1.0
    t = record.time - record.time[0]
    u = -record.acceleration
    dt = np.diff(t)
    if np.allclose(dt, dt[0], rtol=1e-9, atol=0.0):
        _, y, _ = scipy.signal.lsim((A, B, C, np.zeros((k, 1))), u, t, interp=True)
        return np.asarray(y).reshape(t.size, k)
    return (C @ _foh_states(A, B[:, 0], t, u).T).T       # uneven steps: same exact update


def _foh_states(A, b, t, u) -> np.ndarray:
    """States of ``ẋ = A x + b u`` from rest with ``u`` linear between samples (exact)."""
    n = A.shape[0]
    x = np.zeros((t.size, n))
    cache = {}
    for i in range(1, t.size):
        h = t[i] - t[i - 1]
        key = round(h, 12)
        if key not in cache:
            cache[key] = augmented_exponential(A, b, h)
        Ad, g0, g1 = cache[key]
        # u(τ) = u0 + (u1 − u0) τ/h  →  x1 = Ad x0 + g0 u0 + g1 (u1 − u0)
        x[i] = Ad @ x[i - 1] + g0 * u[i - 1] + g1 * (u[i] - u[i - 1])
    return x


# ---- runs and numbers ----------------------------------------------------------------

def _rocking_mask(pivot: np.ndarray) -> np.ndarray:
    return pivot != 0


def _time_fraction(time: np.ndarray, mask: np.ndarray) -> float:
    """Fraction of the duration where ``mask`` holds (left-point weights)."""
    dt = np.diff(time)
    total = time[-1] - time[0]
    return float(np.sum(dt[mask[:-1]]) / total) if total > 0 else 0.0


def _rel(x, ref) -> float:
    return float((x - ref) / ref) if ref else float("nan")


def _setup(system) -> dict:
    b = system.building
    md = b.modes
    d = {"stories": b.stories, "T1_s": float(md.periods[0]), "damping": b.damping,
         "p2_per_s2": float(system.p2),
         "resisting_over_inertia_per_s2": float(system.resisting_moment / system.inertia),
         "aspect_ratio": float(system.aspect_ratio), "overturning_angle_rad": float(system.overturning_angle),
         "critical_base_shear_N": float(system.critical_base_shear),
         "resisting_moment_Nm": float(system.resisting_moment), "inertia_kgm2": float(system.inertia),
         "omega_rad_s": md.frequencies[:3].tolist(), "effective_mass_kg": md.effective_mass[:3].tolist(),
         "effective_height_m": md.effective_height[:3].tolist(), "total_mass_kg": b.total_mass}
    um = uplifted_modes(system)
    lam = um.frequencies[0] ** 2
    D1 = lam * system.modal_lever / (md.frequencies**2 - lam)              # Eq 26 / 29, D coordinates
    Vn = md.frequencies**2 * md.effective_mass * D1
    _, root2 = secular_roots(system.p2, md.frequencies[:1], secular_weights(system)[:1])
    d.update({"uplifted_omega_rad_s": um.frequencies[:3].tolist(), "uplifted_ratios": um.ratios[:3].tolist(),
              "uplifted_omega1_2dof_rad_s": float(np.sqrt(root2[0])),
              "uplifted_mode1_base_shear_shares": (Vn[:3] / np.sum(np.abs(Vn))).tolist()})
    if isinstance(system, Foundation):
        d.update({"half_width_m": system.half_width, "base_mass_kg": system.mass,
                  "h1_star_m": float(md.effective_height[0]), "m_t_kg": system.total_mass})
    else:
        d.update({"column_half_height_m": system.column_half_height,
                  "column_half_width_m": system.column_half_width,
                  "columns": system.columns, "column_mass_kg": system.column_mass,
                  "cap_mass_kg": system.cap_mass,
                  "gamma": float(system.gamma), "eta": float(system.eta), "M_theta_kg": system.M_theta,
                  "restitution": float(system.restitution)})
    return d


def _analyse(system, record: Record, *, energy: bool) -> dict:
    """Full model, 2DOF surrogate and the fixed-base SDOF responses of one system/record."""
    b = system.building
    md = b.modes
    full = simulate(system, record, model="full", energy=energy)
    sur = simulate(system, record, model="surrogate", modes=1, energy=energy)
    D_sdof = sdof_displacements(record, md.frequencies, b.damping)          # (T, N)
    roof = md.modal_vectors[-1]                                            # Ψ_N,n: q_n with φ_N,n = 1
    V_sdof = D_sdof * (md.frequencies**2 * md.effective_mass)              # V_b,n of the fixed base
    return {"system": system, "record": record, "full": full, "surrogate": sur, "D_sdof": D_sdof,
            "V_sdof": V_sdof, "roof": roof}


def _numbers(a: dict) -> dict:
    """The numbers of the response, base-shear and Yim–Chopra tables for one run."""
    full, sur, rec, system = a["full"], a["surrogate"], a["record"], a["system"]
    roof = a["roof"]
    t_end = full.time[-1]
    on = rec.time <= t_end
    out = {"theta_max_full_rad": full.theta_max, "theta_max_2dof_rad": sur.theta_max,
           "theta_max_error": _rel(sur.theta_max, full.theta_max),
           "uplifts_full": full.uplifts, "impacts_full": full.impacts,
           "uplifts_2dof": sur.uplifts, "impacts_2dof": sur.impacts,
           "overturned_full": full.overturned, "overturned_2dof": sur.overturned,
           "rocking_time_fraction_full": _time_fraction(full.time, _rocking_mask(full.pivot)),
           "energy_balance_error_full": full.energy_balance_error,
           "roof_displacement_max_full_m": full.roof_displacement_max,
           "roof_displacement_max_2dof_m": sur.roof_displacement_max}
    for n in (0, 1):
        q_full = full.D[:, n] * roof[n]
        q_sdof = a["D_sdof"][on, n] * roof[n]
        q_full_s = np.interp(rec.time[on], full.time, q_full)
        out[f"q{n + 1}_max_full_m"] = float(np.max(np.abs(q_full)))
        out[f"q{n + 1}_max_sdof_m"] = float(np.max(np.abs(q_sdof)))
        out[f"q{n + 1}_nrmse_full_vs_sdof"] = float(np.sqrt(np.mean((q_full_s - q_sdof) ** 2))
                                                     / np.sqrt(np.mean(q_sdof**2)))
        out[f"q{n + 1}_correlation_full_vs_sdof"] = float(np.corrcoef(q_full_s, q_sdof)[0, 1])
    # base shear: running sums of the full model's modal base shears
    Vn = full.modal_base_shears
    cum = np.cumsum(Vn, axis=1)
    Vc = float(system.critical_base_shear)
    out["critical_base_shear_N"] = Vc
    out["base_shear_max_full_N"] = full.base_shear_max
    for k in PARTIAL_SUMS:
        out[f"base_shear_sum{k}_max_N"] = float(np.max(np.abs(cum[:, k - 1])))
    out["base_shear_max_over_critical"] = full.base_shear_max / Vc
    out["base_shear_sum1_max_over_critical"] = out["base_shear_sum1_max_N"] / Vc
    out["time_fraction_above_critical"] = _time_fraction(full.time, np.abs(full.base_shear) > Vc)
    i_pk = int(np.argmax(np.abs(full.base_shear)))
    t_pk = float(full.time[i_pk])
    before = [e for e in full.events if e.time <= t_pk + 1e-12]
    out["base_shear_peak_time_s"] = t_pk
    out["rocking_at_base_shear_peak"] = bool(full.pivot[i_pk] != 0)
    out["last_event_before_peak"] = ({"kind": before[-1].kind, "time_s": before[-1].time} if before else None)
    impacts = [e.time for e in before if e.kind == "impact"]
    out["last_impact_before_peak_s"] = impacts[-1] if impacts else None
    if not isinstance(system, Foundation):
        # at rest |M_o| ≤ M_r bounds |Σ m ü_abs| by V_c + (m_b + N_c m_c/2)|ü_g| (Eq 19 divided by 2H)
        extra = system.cap_mass + 0.5 * system.columns * system.column_mass
        out["at_rest_bound_N"] = Vc + extra * rec.pga
    # Yim–Chopra
    V2 = sur.base_shear_max
    Vsd = np.max(np.abs(a["V_sdof"]), axis=0)                           # (N,) SDOF peaks per mode
    srss2 = float(np.hypot(V2, Vsd[1]))
    srss_all = float(np.sqrt(V2**2 + np.sum(Vsd[1:] ** 2)))
    higher = a["V_sdof"][:, 1:].sum(axis=1)                              # Σ_{n≥2} V_n^SDOF(t)
    th_sum = float(np.max(np.abs(sur.base_shear + np.interp(sur.time, rec.time, higher))))
    fixed = float(np.max(np.abs(a["V_sdof"].sum(axis=1))))
    Vf = full.base_shear_max
    out["yim_chopra"] = {
        "full_N": Vf, "two_dof_N": V2, "two_dof_error": _rel(V2, Vf),
        "sdof_peaks_N": Vsd.tolist(),
        "srss_mode2_N": srss2, "srss_mode2_error": _rel(srss2, Vf),
        "srss_modes2toN_N": srss_all, "srss_modes2toN_error": _rel(srss_all, Vf),
        "time_history_sum_N": th_sum, "time_history_sum_error": _rel(th_sum, Vf),
        "fixed_base_N": fixed,
        "srss_closer_than_2dof": bool(abs(srss_all - Vf) < abs(V2 - Vf)),
    }
    return out


# ---- figures --------------------------------------------------------------------------

def _count(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def _window_end(record: Record, responses) -> float:
    """End of the plotted window [s]: 8 s after the later of the last event and the 95 %
    Arias-intensity time, rounded up to 5 s, at most the record's end."""
    arias = np.cumsum(record.acceleration**2)
    t95 = float(record.time[np.searchsorted(arias, 0.95 * arias[-1])])
    last = max([e.time for r in responses for e in r.events] + [t95])
    return float(min(record.time[-1], 5.0 * np.ceil((last + 8.0) / 5.0)))


def _shade_rocking(ax, resp, label=False):
    mask = _rocking_mask(resp.pivot)
    ax.fill_between(resp.time, 0, 1, where=mask, transform=ax.get_xaxis_transform(), color="#f4a261",
                    alpha=0.22, lw=0, step="post", label="full model rocking" if label else None)


def response_figure(analyses: dict, record_label: str, fig_no: int, path: Path, *, pdf: bool = True) -> None:
    """Fig 5 / 6: θ(t) full vs 2DOF; q_1(t), q_2(t) full vs fixed-base SDOF; foundation
    left, podium right."""
    plt = _plt()
    fig, axes = plt.subplots(3, 2, figsize=(14, 9.6), constrained_layout=True, sharex=True)
    for c, base in enumerate(BASES):
        a = analyses[base]
        full, sur, rec, roof = a["full"], a["surrogate"], a["record"], a["roof"]
        md = a["system"].building.modes
        ax = axes[0, c]
        _shade_rocking(ax, full, label=True)
        ax.plot(full.time, full.theta * 1e3, color="k", lw=1.0, label="full model (10 modes)")
        ax.plot(sur.time, sur.theta * 1e3, color="C3", lw=1.0, ls="--", label="2DOF surrogate (mode 1)")
        ax.set_ylabel("rocking angle θ [mrad]")
        what = "FOUNDATION (h*₁/B = 5)" if base == "foundation" else "PODIUM (H = 10 m, H/B = 5)"
        ax.set_title(f"{what} — θ_max: full {full.theta_max * 1e3:.2f}, 2DOF {sur.theta_max * 1e3:.2f} mrad; "
                     f"{_count(full.uplifts, 'uplift')}, {_count(full.impacts, 'impact')}", fontsize=9.5)
        if c == 0:
            ax.legend(fontsize=8, loc="upper right", framealpha=0.9)
        for n in (0, 1):
            ax = axes[n + 1, c]
            _shade_rocking(ax, full)
            ax.plot(full.time, full.D[:, n] * roof[n] * 1e3, color="k", lw=0.9,
                    label=f"full model q{n + 1}")
            ax.plot(rec.time, a["D_sdof"][:, n] * roof[n] * 1e3, color="C0", lw=0.9, alpha=0.85,
                    label=f"fixed-base SDOF (ω{n + 1} = {md.frequencies[n]:.2f} rad/s, "
                          f"ζ = {a['system'].building.damping:g}, Γ{n + 1}·ü_g)")
            ax.set_ylabel(f"q{n + 1} [mm] (φ{n + 1} = 1 at roof)")
            ax.set_title(f"mode {n + 1}: peak |q{n + 1}| "
                         f"full {np.max(np.abs(full.D[:, n] * roof[n])) * 1e3:.1f} mm, "
                         f"SDOF {np.max(np.abs(a['D_sdof'][:, n] * roof[n])) * 1e3:.1f} mm", fontsize=9.5)
            if c == 0:
                ax.legend(fontsize=8, loc="upper right", framealpha=0.9)
        axes[2, c].set_xlabel("time t [s]")
    rec = analyses["foundation"]["record"]
    t_end = _window_end(rec, [analyses[b]["full"] for b in BASES] + [analyses[b]["surrogate"] for b in BASES])
    for ax in axes.flat:
        ax.grid(alpha=0.3)
        ax.set_xlim(rec.time[0], t_end)
    fig.suptitle(f"Fig {fig_no} — 10-story shear building, T₁ = 1 s, on a rocking foundation (left) "
                 f"and a rocking podium (right), {record_label} (PGA {rec.pga / G:.2f} g)\n"
                 f"shaded: the full model rocks"
                 + (f"; record continues to {rec.time[-1]:.0f} s with small motion"
                    if t_end < rec.time[-1] else ""),
                 fontsize=11)
    fig.savefig(path, dpi=150)
    if pdf:
        fig.savefig(path.with_suffix(".pdf"))
    plt.close(fig)


def base_shear_figure(a: dict, base: str, record_label: str, fig_no: int, path: Path, *,
                      pdf: bool = True) -> None:
    """Fig 7 / 8: total base shear and running sums of the modal base shears (full
    model), critical base shear ±V_c; whole record on top, zoom around the peak below."""
    plt = _plt()
    full, system = a["full"], a["system"]
    N = system.building.stories
    cum = np.cumsum(full.modal_base_shears, axis=1) * _MN
    total = full.base_shear * _MN
    Vc = system.critical_base_shear * _MN
    t = full.time
    i_pk = int(np.argmax(np.abs(total)))
    t0, t1 = max(t[0], t[i_pk] - ZOOM_HALF_WIDTH), min(t[-1], t[i_pk] + ZOOM_HALF_WIDTH)
    if base == "podium":
        vc_label = f"±V_c = M_θ g B/(2H) = {Vc:.2f} MN"
        what = "rocking podium (H = 10 m, H/B = 5)"
    else:
        vc_label = f"±V*_c,1 = m_t g B/h*₁ = {Vc:.2f} MN"
        what = "rocking foundation (h*₁/B = 5)"
    fig, axes = plt.subplots(2, 1, figsize=(12, 8.2), constrained_layout=True, height_ratios=[1, 1.25])
    colors = {1: "C0", 2: "C1", 3: "C2"}
    for ax, zoom in zip(axes, (False, True)):
        _shade_rocking(ax, full, label=not zoom)
        ax.plot(t, total, color="k", lw=1.8 if zoom else 1.0, label=f"V_b,total (all {N} modes)")
        for k in PARTIAL_SUMS:
            lab = "V_b,1" if k == 1 else "V_b,1 + … + V_b," + str(k)
            ax.plot(t, cum[:, k - 1], color=colors[k], lw=1.0 if zoom else 0.7, label=lab,
                    ls="-" if k == 1 else "--" if k == 2 else ":")
        for s in (1, -1):
            ax.axhline(s * Vc, color="C3", lw=1.2, ls="-.", label=vc_label if s == 1 else None)
        ax.set_ylabel("base shear V_b [MN]")
        ax.grid(alpha=0.3)
        if zoom:
            ax.set_xlim(t0, t1)
            sel = (t >= t0) & (t <= t1)
            lim = 1.08 * max(np.max(np.abs(cum[sel])), Vc)
            ax.set_ylim(-lim, lim)
            ax.set_title(f"zoom around the peak |V_b,total| = {abs(total[i_pk]):.2f} MN "
                         f"at t = {t[i_pk]:.2f} s", fontsize=10)
            ax.set_xlabel("time t [s]")
        else:
            t_end = _window_end(a["record"], [full, a["surrogate"]])
            ax.set_xlim(t[0], t_end)
            ax.set_title("strong motion and rocking"
                         + (f" (record continues to {t[-1]:.0f} s with small motion)"
                            if t_end < t[-1] else ""),
                         fontsize=10)
            ax.legend(fontsize=8, loc="upper right", ncols=3)
    fig.suptitle(f"Fig {fig_no} — 10-story shear building on a {what}, {record_label}, full model:\n"
                 f"total base shear and running sums of the modal base shears V_b,n = ω_n² m*_n D_n; "
                 f"shaded: rocking", fontsize=11)
    fig.savefig(path, dpi=150)
    if pdf:
        fig.savefig(path.with_suffix(".pdf"))
    plt.close(fig)


# ---- the section ----------------------------------------------------------------------

def _pct(x) -> str:
    return f"{x:+.0%}" if np.isfinite(x) else "—"


def run(out_dir: Path, *, quick: bool, records: dict, progress=None) -> dict:
    """§4 on the two records of ``records`` (keys ``el_centro``, ``northridge``)."""
    out_dir = Path(out_dir)
    systems = {base: load_system(PRESETS[base]) for base in BASES}
    figures, tables, notes = [], [], []
    results: dict = {"presets": dict(PRESETS)}

    setup = {base: _setup(systems[base]) for base in BASES}
    for base in BASES:
        setup[base]["paper"] = PAPER_SETUP[base]
    results["setup"] = setup
    tables.append(_setup_table(setup))

    analyses: dict = {}
    numbers: dict = {}
    for key, _ in RECORDS:
        analyses[key] = {base: _analyse(systems[base], records[key], energy=not quick) for base in BASES}
        numbers[key] = {base: _numbers(analyses[key][base]) for base in BASES}
        if progress:
            progress(advance=1)
    results["records"] = _records_summary(records)
    results["response"] = {key: {base: {k: v for k, v in numbers[key][base].items() if k != "yim_chopra"}
                                 for base in BASES} for key, _ in RECORDS}
    results["yim_chopra"] = {key: {base: numbers[key][base]["yim_chopra"] for base in BASES}
                             for key, _ in RECORDS}

    for (key, label), fig_no in zip(RECORDS, (5, 6)):
        figures.append(_modal_response_figure(analyses[key], records[key].name or label, fig_no, out_dir,
                                              key=key, quick=quick))
    nr = records["northridge"].name or "Northridge"
    for base, fig_no in (("podium", 7), ("foundation", 8)):
        figures.append(_base_shear_sums_figure(analyses["northridge"][base], base, nr, fig_no, out_dir,
                                               quick=quick))
    if progress:
        progress(advance=1)

    tables.append(_response_table(numbers, records))
    tables.append(_base_shear_table(numbers, records))
    tables.append(_yim_chopra_table(numbers, records))

    notes.append(_MODELS_NOTE)
    notes.append(_yim_chopra_note(results["yim_chopra"], records))
    notes.append(_critical_base_shear_note(results["response"]["northridge"], nr))
    notes.append(_RECORDS_NOTE)
    notes.append(_higher_modes_note(setup["foundation"], setup["podium"]))
    notes.append(_modal_coordinates_note(results["response"], records))
    results["figures"] = [str(fg["path"].name) for fg in figures]
    return {"results": results, "figures": figures, "tables": tables, "notes": notes}


# ---- the setups -------------------------------------------------------------------------

def _setup_table(setup: dict) -> dict:
    """The two setups' numbers (:func:`_setup`) beside the paper's (:data:`PAPER_SETUP`)."""
    f, p = setup["foundation"], setup["podium"]
    rows = ["| system | quantity | ours | paper |", "|---|---|---|---|",
            f"| foundation | p² = −L₀ʳ g/I_θ [s⁻²] | {f['p2_per_s2']:.3f} | "
            f"{PAPER_SETUP['foundation']['p2']} |",
            f"| foundation | h*₁/B | {f['aspect_ratio']:.2f} "
            f"(h*₁ = {f['h1_star_m']:.2f} m, B = {f['half_width_m']:.2f} m)"
            f" | {PAPER_SETUP['foundation']['aspect_ratio']:g} |",
            f"| foundation | m_t g B/I_θ [s⁻²] | {f['resisting_over_inertia_per_s2']:.3f} | "
            f"{PAPER_SETUP['foundation']['resisting_over_inertia']} |",
            f"| foundation | base mass m_b; θ_ov = m_t B/L₀ʳ; V*_c,1 | {f['base_mass_kg']:.0f} kg; "
            f"{f['overturning_angle_rad']:.3f} rad; {f['critical_base_shear_N'] * _MN:.2f} MN | — |",
            f"| podium | p² = −M_θ g H/I_θ,p [s⁻²] | {p['p2_per_s2']:.3f} | {PAPER_SETUP['podium']['p2']} |",
            f"| podium | H/B | {p['aspect_ratio']:.2f} (H = {p['column_half_height_m']:g} m, "
            f"B = {p['column_half_width_m']:g} m) | {PAPER_SETUP['podium']['aspect_ratio']:g} |",
            f"| podium | M_θ g B/I_θ,p [s⁻²] | {p['resisting_over_inertia_per_s2']:.3f} | "
            f"{PAPER_SETUP['podium']['resisting_over_inertia']} |",
            f"| podium | γ; η; r (Eq 21); θ_ov = B/H; V_c | {p['gamma']:g}; {p['eta']:g}; "
            f"{p['restitution']:.3f}; "
            f"{p['overturning_angle_rad']:.3f} rad; {p['critical_base_shear_N'] * _MN:.2f} MN | — |",
            f"| both | T₁; ω₁, ω₂, ω₃ [rad/s]; m*₁/m_s | {f['T1_s']:g} s; "
            + ", ".join(f"{w:.2f}" for w in f["omega_rad_s"])
            + f"; {f['effective_mass_kg'][0] / f['total_mass_kg']:.3f} | 1 s |"]
    for base, d in (("foundation", f), ("podium", p)):
        sh = d["uplifted_mode1_base_shear_shares"]
        rows.append(f"| {base} | uplifted ω₁*, ω₂* [rad/s] (full); ω₁* of the 2DOF; "
                    f"modal base-shear shares of "
                    f"uplifted mode 1 (modes 1, 2, 3) | {d['uplifted_omega_rad_s'][0]:.2f}, "
                    f"{d['uplifted_omega_rad_s'][1]:.2f}; {d['uplifted_omega1_2dof_rad_s']:.2f}; "
                    f"{sh[0]:+.2f}, {sh[1]:+.2f}, {sh[2]:+.2f} | — |")
    return {"title": "§4: the two setups (presets section4-foundation, section4-podium)",
            "markdown": "\n".join(rows)}


def _records_summary(records: dict) -> dict:
    """Name, event, station, PGA [g], step and length of each of the two records."""
    return {key: {"name": records[key].name or label, "event": records[key].event,
                  "station": records[key].station, "pga_g": records[key].pga / G,
                  "dt_s": records[key].dt, "npts": records[key].npts} for key, label in RECORDS}


# ---- Figs 5–8 ---------------------------------------------------------------------------

def _modal_response_figure(analyses: dict, record_label: str, fig_no: int, out_dir: Path, *, key: str,
                           quick: bool) -> dict:
    """Fig 5 (El Centro) or Fig 6 (Northridge): θ and the modal coordinates q₁, q₂ of both
    systems under one record (:func:`response_figure`); returns the figure entry."""
    path = out_dir / f"fig{fig_no}_{key}_modal_response.png"
    response_figure(analyses, record_label, fig_no, path, pdf=not quick)
    return {"path": path, "caption": (
        f"Fig {fig_no} — {record_label}: 10-story shear building (T₁ = 1 s) on a rocking foundation (left, "
        f"h*₁/B = 5) and podium (right, H/B = 5). Top: rocking angle θ of the full model and of the 2DOF "
        f"surrogate. Middle and bottom: modal coordinates q₁, q₂ of the full model beside the fixed-base "
        f"SDOF responses to Γ_n ü_g (frequency ω_n, ζ = 5 %); shaded where the full model rocks.")}


def _base_shear_sums_figure(a: dict, base: str, record_label: str, fig_no: int, out_dir: Path, *,
                            quick: bool) -> dict:
    """Fig 7 (podium) or Fig 8 (foundation): the total base shear and the running sums of
    the modal base shears under Northridge (:func:`base_shear_figure`); returns the figure
    entry."""
    path = out_dir / f"fig{fig_no}_{base}_base_shear_modal_sums.png"
    base_shear_figure(a, base, record_label, fig_no, path, pdf=not quick)
    crit = "V_c = M_θ g B/(2H)" if base == "podium" else "V*_c,1 = m_t g B/h*₁"
    return {"path": path, "caption": (
        f"Fig {fig_no} — {record_label}, rocking {base}: total base shear of the full model and the running "
        f"sums V_b,1, V_b,1+V_b,2, V_b,1+V_b,2+V_b,3 of its modal base shears, with ±{crit}; bottom: zoom "
        f"around the peak.")}


# ---- tables -----------------------------------------------------------------------------

def _response_table(numbers: dict, records: dict) -> dict:
    """Figs 5, 6 in numbers: rocking angle (full vs 2DOF) and modal coordinates (full vs
    fixed-base SDOF) by record and system."""
    rows = ["| record | system | θ_max full [mrad] | θ_max 2DOF [mrad] (error) | uplifts / impacts (full) | "
            "time rocking | peak q₁ full / SDOF [mm] | q₁ NRMSE vs SDOF | peak q₂ full / SDOF [mm] | "
            "q₂ NRMSE vs SDOF | overturned full / 2DOF |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    for key, label in RECORDS:
        for base in BASES:
            n = numbers[key][base]
            rows.append(
                f"| {records[key].name or label} | {base} | {n['theta_max_full_rad'] * 1e3:.2f} | "
                f"{n['theta_max_2dof_rad'] * 1e3:.2f} ({_pct(n['theta_max_error'])}) | {n['uplifts_full']} / "
                f"{n['impacts_full']} | {n['rocking_time_fraction_full']:.0%} | "
                f"{n['q1_max_full_m'] * 1e3:.1f} / "
                f"{n['q1_max_sdof_m'] * 1e3:.1f} | {n['q1_nrmse_full_vs_sdof']:.2f} | "
                f"{n['q2_max_full_m'] * 1e3:.2f} / {n['q2_max_sdof_m'] * 1e3:.2f} | "
                f"{n['q2_nrmse_full_vs_sdof']:.2f} | "
                f"{'yes' if n['overturned_full'] else 'no'} / {'yes' if n['overturned_2dof'] else 'no'} |")
    return {"title": "§4 (Figs 5, 6): rocking angle and modal coordinates — full model vs 2DOF "
                     "surrogate and fixed-base SDOF (q_n with φ_n = 1 at the roof; NRMSE = RMS "
                     "difference / RMS of the SDOF)",
            "markdown": "\n".join(rows)}


def _base_shear_table(numbers: dict, records: dict) -> dict:
    """Figs 7, 8 in numbers: peaks of the running sums of the modal base shears against the
    critical base shear, by record and system."""
    rows = ["| record | system | critical V_c [MN] | peak V_b,1 [MN] | peak V_b,1+2 [MN] | "
            "peak V_b,1+2+3 [MN] | peak V_b,total [MN] | V_b,total / V_c | time with abs(V_b) > V_c |",
            "|---|---|---|---|---|---|---|---|---|"]
    for key, label in RECORDS:
        for base in ("podium", "foundation"):
            n = numbers[key][base]
            rows.append(
                f"| {records[key].name or label} | {base} | {n['critical_base_shear_N'] * _MN:.2f} | "
                f"{n['base_shear_sum1_max_N'] * _MN:.2f} | {n['base_shear_sum2_max_N'] * _MN:.2f} | "
                f"{n['base_shear_sum3_max_N'] * _MN:.2f} | {n['base_shear_max_full_N'] * _MN:.2f} | "
                f"{n['base_shear_max_over_critical']:.2f} | {n['time_fraction_above_critical']:.1%} |")
    return {"title": "§4 (Figs 7, 8): peaks of the running sums of the full model's modal base shears "
                     "against the critical base shear (podium V_c = M_θ g B/(2H); foundation "
                     "V*_c,1 = m_t g B/h*₁)",
            "markdown": "\n".join(rows)}


def _yim_chopra_table(numbers: dict, records: dict) -> dict:
    """The Yim–Chopra estimates of the peak base shear against the full model's, by record
    and system."""
    rows = ["| record | system | full model [MN] | 2DOF [MN] | SRSS 2DOF + SDOF₂ [MN] | "
            "SRSS 2DOF + SDOF₂…₁₀ [MN] | time-history sum 2DOF + SDOF₂…₁₀ [MN] | "
            "fixed base (no uplift) [MN] |",
            "|---|---|---|---|---|---|---|---|"]
    for key, label in RECORDS:
        for base in BASES:
            y = numbers[key][base]["yim_chopra"]
            rows.append(
                f"| {records[key].name or label} | {base} | {y['full_N'] * _MN:.2f} | "
                f"{y['two_dof_N'] * _MN:.2f} "
                f"({_pct(y['two_dof_error'])}) | {y['srss_mode2_N'] * _MN:.2f} "
                f"({_pct(y['srss_mode2_error'])}) | "
                f"{y['srss_modes2toN_N'] * _MN:.2f} ({_pct(y['srss_modes2toN_error'])}) | "
                f"{y['time_history_sum_N'] * _MN:.2f} ({_pct(y['time_history_sum_error'])}) | "
                f"{y['fixed_base_N'] * _MN:.2f} |")
    return {"title": "§4: the Yim–Chopra estimate of the peak base shear (error against the full "
                     "model); SDOF_n = max|ω_n² m*_n D_n| of the fixed-base mode n",
            "markdown": "\n".join(rows)}


# ---- notes ------------------------------------------------------------------------------

_MODELS_NOTE = (
    "The full model keeps all 10 modes (Eq 3 / Eq 20 exactly), the 2DOF surrogate mode 1 only "
    "(Eq 12 / Eq 23); both run on the one exact event-driven integrator. The SDOF responses are exact "
    "for ü_g linear between samples (first-order hold). q_n is plotted with φ_n scaled to 1 at the roof, "
    "i.e. as mode n's share of the roof displacement.")
"""The models compared, and how q_n is drawn."""

_RECORDS_NOTE = (
    "Our El Centro and Northridge are the FEMA P695 near-field fault-normal components "
    "(Imperial Valley-06 / El Centro Array #6 and Northridge-01 / Sylmar – Olive View); the paper does "
    "not say which it used, so its time histories cannot be matched trace by trace.")
"""Which El Centro and Northridge these are."""


def _yim_chopra_note(yc: dict, records: dict) -> str:
    """On the foundation: is the SRSS closer to the full model's peak than the 2DOF alone
    (``yc``: the Yim–Chopra numbers by record and system)?"""
    better = [k for k, _ in RECORDS if yc[k]["foundation"]["srss_closer_than_2dof"]]
    return (
        "Yim–Chopra on the foundation: the SRSS of the 2DOF peak with the higher-mode SDOF peaks is closer "
        "to the full model's peak base shear than the 2DOF alone for "
        + (", ".join(records[k].name or k for k in better) if better else "neither record")
        + "; errors of the 2DOF / SRSS: "
        + "; ".join(f"{records[k].name or lab} {_pct(yc[k]['foundation']['two_dof_error'])} / "
                    f"{_pct(yc[k]['foundation']['srss_modes2toN_error'])}" for k, lab in RECORDS) + ".")


def _critical_base_shear_note(response: dict, nr: str) -> str:
    """Figs 7, 8 against the paper: how far the total base shear exceeds the critical base
    shear under Northridge, and why (``response``: the numbers of both systems under
    Northridge; ``nr``: its name)."""
    pod = response["podium"]
    fdn = response["foundation"]
    ev = fdn["last_event_before_peak"]
    return (
        f"Critical base shear under {nr}. Podium: the paper says the total base shear is bounded by V_c; "
        f"ours sits on ±V_c while the columns rock but peaks at "
        f"{pod['base_shear_max_over_critical']:.2f} V_c "
        f"(t = {pod['base_shear_peak_time_s']:.2f} s, "
        f"{'while rocking' if pod['rocking_at_base_shear_peak'] else 'at rest'}) "
        f"and is above it {pod['time_fraction_above_critical']:.1%} of the time. V_c = M_r/(2H) bounds the "
        f"overturning moment of Eq 19 only, which also holds the cap beam's and columns' inertia: at rest "
        f"|V_b| ≲ V_c + (m_b + N_c m_c/2)|ü_g| = {pod['at_rest_bound_N'] * _MN:.2f} MN at the PGA; "
        f"during rocking the cap's acceleration 2H θ̈ adds to it. V_b,1 alone overshoots more "
        f"({pod['base_shear_sum1_max_over_critical']:.2f} V_c) and the higher modes pull the sum back, "
        f"as the paper explains for M_o. Foundation: the base shear does oscillate about ±V*_c,1 while "
        f"rocking, but "
        f"spikes to {fdn['base_shear_max_over_critical']:.2f} V*_c,1 (V_b,1 alone "
        f"{fdn['base_shear_sum1_max_over_critical']:.2f}) at t = {fdn['base_shear_peak_time_s']:.2f} s"
        + (f", just after an impact at {fdn['last_impact_before_peak_s']:.2f} s"
           if fdn["last_impact_before_peak_s"] is not None else "")
        + (f" and the {ev['kind']} that followed at {ev['time_s']:.2f} s"
           if ev and ev["kind"] != "impact" else "")
        + f". Mode 2 carries most of the excess over the first mode (V_b,1+2 peaks at "
        f"{fdn['base_shear_sum2_max_N'] * _MN:.2f} MN against a total of "
        f"{fdn['base_shear_max_full_N'] * _MN:.2f} MN): "
        "the higher modes are not capped by the uplift, which is why the foundation needs the Yim–Chopra "
        "correction and the podium does not.")


def _higher_modes_note(f: dict, p: dict) -> str:
    """Why the foundation's higher modes matter while it rocks and the podium's do not:
    the first uplifted mode's frequency and its modal base-shear shares (``f``, ``p``: the
    foundation's and the podium's setup)."""
    return (
        f"Why the foundation's higher modes matter while it rocks: its first uplifted mode has ω₁* = "
        f"{f['uplifted_omega_rad_s'][0]:.1f} rad/s (T = {2 * np.pi / f['uplifted_omega_rad_s'][0]:.2f} s), "
        f"close to the fixed-base ω₂ = {f['omega_rad_s'][1]:.1f} rad/s, and in its shape the fixed-base "
        f"mode 2 carries {abs(f['uplifted_mode1_base_shear_shares'][1]):.0%} of the modal base shears "
        f"against "
        f"{abs(f['uplifted_mode1_base_shear_shares'][0]):.0%} for mode 1, "
        + ("with the same sign (they add)"
           if f['uplifted_mode1_base_shear_shares'][0] * f['uplifted_mode1_base_shear_shares'][1] > 0
           else "with opposite signs") + ". The 2DOF surrogate, "
        f"which has no mode 2, puts its uplifted frequency at {f['uplifted_omega1_2dof_rad_s']:.1f} rad/s: "
        f"it still tracks θ (a slow motion) but not the base shear during rocking (Fig 8: the "
        f"≈ {2 * np.pi / f['uplifted_omega_rad_s'][0]:.2f} s "
        f"oscillation of V_b while rocking is this uplifted mode). "
        f"On the podium ω₁* = {p['uplifted_omega_rad_s'][0]:.1f} "
        f"rad/s stays well below ω₂ and mode 1 carries "
        f"{abs(p['uplifted_mode1_base_shear_shares'][0]):.0%} of "
        f"its base shear, mode 2 {abs(p['uplifted_mode1_base_shear_shares'][1]):.0%} "
        + ("with the opposite sign (it cancels part of mode 1, as the paper argues for the podium)."
           if p['uplifted_mode1_base_shear_shares'][0] * p['uplifted_mode1_base_shear_shares'][1] < 0
           else "with the same sign."))


def _modal_coordinates_note(response: dict, records: dict) -> str:
    """Figs 5, 6 against the paper: q₁ departs from its SDOF once the system rocks, q₂ keeps
    its amplitude but not its phase (``response``: the numbers by record and system)."""
    q = {k: {b: response[k][b] for b in BASES} for k, _ in RECORDS}
    return (
        "Modal coordinates (Figs 5, 6). Before the first uplift the full model's q_n equal the fixed-base "
        "SDOF responses to round-off (a check of both). Afterwards q₁ departs from its SDOF "
        "(it is held near the level that lifts the base while the system rocks; NRMSE "
        + ", ".join(f"{records[k].name or lab} {q[k]['foundation']['q1_nrmse_full_vs_sdof']:.2f} / "
                    f"{q[k]['podium']['q1_nrmse_full_vs_sdof']:.2f}" for k, lab in RECORDS)
        + " foundation / podium), as the paper says. q₂ keeps the SDOF's amplitude (peaks "
        + ", ".join(f"{records[k].name or lab} {q[k]['foundation']['q2_max_full_m'] * 1e3:.1f} / "
                    f"{q[k]['podium']['q2_max_full_m'] * 1e3:.1f} mm against "
                    f"{q[k]['foundation']['q2_max_sdof_m'] * 1e3:.1f} mm" for k, lab in RECORDS)
        + ") but, once rocking starts, not its phase: the impacts re-excite it (the paper's 'spiky' q₂), and "
          "after long rocking (Northridge) the traces differ as much as they agree (NRMSE ≈ 1).")
