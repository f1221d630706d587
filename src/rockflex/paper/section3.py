"""Paper §3 — influence of uplift on the higher modes (Figs 3 and 4).

The uplifted-to-fixed frequency ratios ``ω*_1/ω_1`` and ``ω*_2/ω_2`` (undamped
rocking-phase pencil, secular equations 28 / 30; :func:`rockflex.frequency_study.frequency_ratios`)
over the fundamental period ``T_1`` × aspect ratio, for uniform 10-story shear (ρ = ∞) and
flexural (ρ = 0) buildings, story height 3 m, uniform floor masses:

- Fig 3, rocking foundation: ``h*_1/B`` = 2.5–20, ``T_1`` = 0.4–4 s, base mass = one
  floor mass (preset ``section3-foundation``);
- Fig 4, rocking podium: ``H/B`` = 3–15, ``T_1`` = 0.4–4 s, story-high columns
  (``2H`` = 3 m, DESIGN.md §1 note 10), ``γ = m_b/(N_c m_c)`` = 10, cap beam of one
  floor mass (``η`` = 10), 4 columns (preset ``section3-podium``).

``p/ω_1`` (``p = √(−p²)``) is drawn over the ratio maps. The variants the text mentions
(5 and 15 stories; podium γ = 1, 20 and η = 5, 20) are summarised as min–max ranges, and
the paper's statements are set beside ours.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..studies.frequency_study import frequency_ratios

KINDS = ("shear", "flexural")
KIND_LABEL = {"shear": "shear building (ρ = ∞)", "flexural": "flexural building (ρ = 0)"}
BASES = ("foundation", "podium")
AR_LABEL = {"foundation": "aspect ratio h*₁/B", "podium": "column aspect ratio H/B"}
AR_RANGE = {"foundation": (2.5, 20.0), "podium": (3.0, 15.0)}
PERIOD_RANGE = (0.4, 4.0)
"""T_1 [s] of Figs 3 and 4."""
STORIES = 10
GAMMA = 10.0
ETA = 10.0

# Grid sizes (aspect ratio × period): the figures, and the variants' range table.
GRID_FULL = (24, 19)
GRID_QUICK = (9, 7)
VARIANT_GRID_FULL = (11, 10)
VARIANT_GRID_QUICK = (5, 4)

VARIANTS = {
    "foundation": (
        ("N10", "10 stories (Fig 3)", {}),
        ("N5", "5 stories", {"stories": 5}),
        ("N15", "15 stories", {"stories": 15}),
    ),
    "podium": (
        ("N10", "10 stories, γ = 10, η = 10 (Fig 4)", {}),
        ("N5", "5 stories (cap = one floor, η = 5)", {"stories": 5}),
        ("N15", "15 stories (cap = one floor, η = 15)", {"stories": 15}),
        ("gamma1", "γ = 1", {"gamma": 1.0}),
        ("gamma20", "γ = 20", {"gamma": 20.0}),
        ("eta5", "η = 5", {"eta": 5.0}),
        ("eta20", "η = 20", {"eta": 20.0}),
    ),
}
"""Variant id, label and the arguments of :func:`frequency_ratios` that change (the rest
stays at 10 stories, γ = 10, η = 10; a 5- or 15-story podium keeps a cap of one floor)."""

PAPER = {
    "foundation": {"omega1_max_flexural": 4.0, "omega2_max_shear": 1.6, "omega2_max_flexural": 2.0,
                   "p_over_omega1": (0.05, 0.4)},
    "podium": {"omega1": (1.1, 1.6), "omega2": (1.1, 1.3), "p_over_omega1": (0.12, 1.2)},
}
"""The paper's numbers in §3 (ratios ω*_n/ω_n)."""


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _grid(base: str, shape) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = AR_RANGE[base]
    return np.linspace(lo, hi, shape[0]), np.linspace(*PERIOD_RANGE, shape[1])


def _study(kind: str, base: str, shape, stories: int = STORIES, gamma: float = GAMMA,
           eta: float | None = None) -> dict:
    """Ratios on an (aspect ratio × period) grid as plain arrays."""
    ar, T = _grid(base, shape)
    kw = {"gamma": gamma, "eta": eta} if base == "podium" else {}
    ds = frequency_ratios(kind, stories, base, ar, T, **kw)
    return {"aspect_ratio": ar, "period": T, "ratio": ds["ratio"].values,
            "p_over_omega1": ds["p_over_omega1"].values}


def _span(a) -> list[float]:
    return [float(np.min(a)), float(np.max(a))]


def _ranges(d: dict) -> dict:
    return {"omega1_ratio": _span(d["ratio"][0]), "omega2_ratio": _span(d["ratio"][1]),
            "p_over_omega1": _span(d["p_over_omega1"])}


def _crossing(shear: dict, flex: dict, mode: int) -> dict:
    """Where the shear building's ratio exceeds the flexural one's (same grid).

    For each period, the aspect ratio at which ``ratio_shear − ratio_flexural`` changes
    sign (linear interpolation); ``None`` if it does not change sign on the grid.
    """
    ar = shear["aspect_ratio"]
    d = shear["ratio"][mode] - flex["ratio"][mode]            # (aspect ratio, period)
    cross = []
    for j in range(d.shape[1]):
        col = d[:, j]
        idx = np.flatnonzero(np.sign(col[:-1]) != np.sign(col[1:]))
        if idx.size:
            i = idx[0]
            cross.append(float(ar[i] + (ar[i + 1] - ar[i]) * col[i] / (col[i] - col[i + 1])))
    return {"fraction_of_grid_shear_higher": float(np.mean(d > 0)),
            "shear_higher_everywhere": bool(np.all(d > 0)),
            "flexural_higher_everywhere": bool(np.all(d < 0)),
            "crossing_aspect_ratio": _span(cross) if cross else None}


def _spread(d: dict, mode: int) -> dict:
    """How much the ratio changes along T_1 (at fixed aspect ratio) and along the aspect
    ratio (at fixed T_1), relative to its minimum; and the change over the slenderest
    quarter of the aspect-ratio range (the plateau)."""
    r = d["ratio"][mode]
    ar = d["aspect_ratio"]
    along_T = (r.max(axis=1) - r.min(axis=1)) / r.min(axis=1)
    along_ar = (r.max(axis=0) - r.min(axis=0)) / r.min(axis=0)
    q = np.searchsorted(ar, ar[0] + 0.75 * (ar[-1] - ar[0]))
    last_quarter = (r[-1] - r[q]) / r[q]
    return {"max_relative_change_along_period": float(along_T.max()),
            "mean_relative_change_along_period": float(along_T.mean()),
            "max_relative_change_along_aspect_ratio": float(along_ar.max()),
            "mean_relative_change_along_aspect_ratio": float(along_ar.mean()),
            "relative_change_last_quarter_of_aspect_ratio": float(np.max(np.abs(last_quarter))),
            "last_quarter_from": float(ar[q])}


def ratio_figure(base: str, data: dict, path: Path, fig_no: int, *, pdf: bool = True) -> None:
    """2×2 panels (rows: mode 1, mode 2; columns: shear, flexural): the ratio as a colour
    map with labelled contours, ``p/ω_1`` as white dashed labelled contours, and the line
    where the two buildings' ratios are equal."""
    plt = _plt()
    from matplotlib.lines import Line2D
    from matplotlib.ticker import MaxNLocator

    crossing = False
    fig, axes = plt.subplots(2, 2, figsize=(11.5, 9.0), constrained_layout=True, sharex=True, sharey=True)
    for m in range(2):
        lo = min(float(data[k]["ratio"][m].min()) for k in KINDS)
        hi = max(float(data[k]["ratio"][m].max()) for k in KINDS)
        levels = MaxNLocator(nbins=16).tick_values(lo, hi)
        for c, kind in enumerate(KINDS):
            d = data[kind]
            ax = axes[m, c]
            T, ar = np.meshgrid(d["period"], d["aspect_ratio"])
            cf = ax.contourf(T, ar, d["ratio"][m], levels=levels, cmap="viridis", extend="neither")
            r = d["ratio"][m]
            lines = MaxNLocator(nbins=9, steps=[1, 2, 2.5, 5, 10]).tick_values(r.min(), r.max())
            lines = lines[(lines > r.min()) & (lines < r.max())]
            cs = ax.contour(T, ar, r, levels=lines, colors="k", linewidths=0.6)
            ax.clabel(cs, fmt="%.2f", fontsize=7, manual=_label_points(cs, 0.4))
            cp = ax.contour(T, ar, d["p_over_omega1"], levels=_p_levels(d["p_over_omega1"]), colors="w",
                            linestyles="--", linewidths=1.0)
            ax.clabel(cp, fmt="p/ω₁=%.2f", fontsize=7, colors="w", manual=_label_points(cp, 0.75))
            other = data[KINDS[1 - c]]
            diff = d["ratio"][m] - other["ratio"][m]
            if diff.min() < 0 < diff.max():
                crossing = True
                ax.contour(T, ar, diff, levels=[0.0], colors="#ff4fa0", linewidths=2.0, linestyles=":")
            name = "ω₁*/ω₁" if m == 0 else "ω₂*/ω₂"
            ax.set_title(f"{name}, {STORIES}-story {KIND_LABEL[kind]}\nrange {d['ratio'][m].min():.2f}–"
                         f"{d['ratio'][m].max():.2f}", fontsize=10)
            if m == 1:
                ax.set_xlabel("fixed-base fundamental period T₁ [s]")
            if c == 0:
                ax.set_ylabel(AR_LABEL[base])
        cb = fig.colorbar(cf, ax=axes[m, :], shrink=0.95, pad=0.01)
        cb.set_label("uplifted / fixed-base frequency " + ("ω₁*/ω₁" if m == 0 else "ω₂*/ω₂"))
    handles = [Line2D([], [], color="k", lw=0.6, label="frequency ratio (labelled contours)"),
               Line2D([], [], color="w", lw=1.0, ls="--",
                      label="p/ω₁, rocking-to-flexure frequency ratio (p = √(−p²))"),
               Line2D([], [], color="#ff4fa0", lw=2.0, ls=":", label="shear and flexural ratios equal")]
    if not crossing:
        handles = handles[:2]
    fig.legend(handles=handles, loc="outside lower center", ncols=3, fontsize=8, facecolor="0.6",
               framealpha=1.0)
    if base == "foundation":
        what = "rocking foundation (base mass = one floor mass)"
    else:
        what = f"rocking podium (story-high columns 2H = 3 m, γ = {GAMMA:g}, η = {ETA:g}, 4 columns)"
    fig.suptitle(f"Fig {fig_no} — uplifted-to-fixed frequency ratios of {STORIES}-story buildings "
                 f"on a {what}", fontsize=11)
    fig.savefig(path, dpi=150)
    if pdf:
        fig.savefig(path.with_suffix(".pdf"))
    plt.close(fig)


def _label_points(cs, frac: float) -> list[tuple[float, float]]:
    """One label position per contour level: the point at ``frac`` of the longest piece
    of that level's line (keeps labels off the panel edges and apart from each other)."""
    pts = []
    for segs in cs.allsegs:
        segs = [s for s in segs if len(s) > 1]
        if not segs:
            continue
        seg = max(segs, key=lambda s: np.sum(np.hypot(*np.diff(s, axis=0).T)))
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(seg, axis=0).T))])
        i = int(np.searchsorted(arc, frac * arc[-1]))
        pts.append(tuple(seg[min(i, len(seg) - 1)]))
    return pts


def _p_levels(p):
    cands = np.array([0.05, 0.075, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.2])
    lv = cands[(cands > p.min()) & (cands < p.max())]
    return lv if lv.size else np.linspace(p.min(), p.max(), 4)[1:-1]


def _fmt(span, digits=2) -> str:
    return f"{span[0]:.{digits}f}–{span[1]:.{digits}f}"


def run(out_dir: Path, *, quick: bool, records: dict | None = None, progress=None) -> dict:
    """§3: Figs 3 and 4, the variants' range table and the paper's statements beside ours.

    ``records`` is not used (the study is modal); it is accepted for the common interface.
    """
    out_dir = Path(out_dir)
    shape = GRID_QUICK if quick else GRID_FULL
    vshape = VARIANT_GRID_QUICK if quick else VARIANT_GRID_FULL
    results: dict = {"grid": {"figures": list(shape), "variants": list(vshape)},
                     "period_range_s": list(PERIOD_RANGE), "stories": STORIES}
    figures, tables, notes = [], [], []

    main = {}
    for base, fig_no in (("foundation", 3), ("podium", 4)):
        main[base], figure = _ratio_map_figure(base, fig_no, shape, out_dir, quick=quick)
        figures.append(figure)
        if progress:
            progress(advance=1)

    ranges = _variant_ranges(main, vshape)
    results["ranges"] = ranges
    tables.append(_ranges_table(ranges))
    if progress:
        progress(advance=1)

    checks = _comparison(main)
    results["comparison"] = checks
    claims = (_foundation_range_claims(ranges["foundation"]["N10"])
              + _foundation_shape_claims(checks["foundation"])
              + _podium_claims(ranges["podium"]["N10"], checks["podium"])
              + _variant_claims(ranges))
    results["claims"] = claims
    tables.append(_claims_table(claims))

    notes.append(_FREQUENCY_NOTE)
    notes.append(_differences_note(checks, ranges))
    return {"results": results, "figures": figures, "tables": tables, "notes": notes}


# ---- Figs 3 and 4 -----------------------------------------------------------------------

def _ratio_map_figure(base: str, fig_no: int, shape, out_dir: Path, *, quick: bool) -> tuple[dict, dict]:
    """Fig 3 (foundation) or Fig 4 (podium): the ratios of both buildings (ρ = ∞, 0) of
    the 10-story setup on the figure grid, drawn; returns (ratios by kind, figure entry)."""
    data = {k: _study(k, base, shape, eta=ETA if base == "podium" else None) for k in KINDS}
    path = out_dir / f"fig{fig_no}_{base}_frequency_ratios.png"
    ratio_figure(base, data, path, fig_no, pdf=not quick)
    lo, hi = AR_RANGE[base]
    return data, {"path": path, "caption": (
        f"Fig {fig_no} — ω₁*/ω₁ (top) and ω₂*/ω₂ (bottom) of {STORIES}-story shear (left) and flexural "
        f"(right) buildings on a rocking {base}, over T₁ = {PERIOD_RANGE[0]:g}–{PERIOD_RANGE[1]:g} s and "
        f"{AR_LABEL[base]} = {lo:g}–{hi:g}; white dashed: p/ω₁; pink dotted: where the shear and "
        f"flexural buildings' ratios are equal.")}


# ---- the variants of the text: ranges -----------------------------------------------------

def _variant_ranges(main: dict, vshape) -> dict:
    """Min–max of ω₁*/ω₁, ω₂*/ω₂ and p/ω₁ of every variant (:data:`VARIANTS`) and building,
    by base and variant id; the 10-story setup's from the figures' grid (``main``), the
    others on the variants' grid ``vshape``."""
    ranges: dict = {}
    for base in BASES:
        ranges[base] = {}
        for vid, label, kw in VARIANTS[base]:
            ranges[base][vid] = {"label": label}
            for kind in KINDS:
                if vid == "N10":
                    d = main[base][kind]
                else:
                    args = dict(kw)
                    if base == "podium":
                        args.setdefault("eta", None if "stories" in kw else ETA)
                    d = _study(kind, base, vshape, **args)
                ranges[base][vid][kind] = _ranges(d)
    return ranges


def _ranges_table(ranges: dict) -> dict:
    """The table of the variants' ranges."""
    rows = ["| base | variant | building | ω₁*/ω₁ | ω₂*/ω₂ | p/ω₁ |", "|---|---|---|---|---|---|"]
    for base in BASES:
        for vid, label, _ in VARIANTS[base]:
            for kind in KINDS:
                rg = ranges[base][vid][kind]
                rows.append(f"| {base} | {label} | {kind} | {_fmt(rg['omega1_ratio'])} | "
                            f"{_fmt(rg['omega2_ratio'])} | {_fmt(rg['p_over_omega1'], 3)} |")
    return {"title": "§3: ranges (min–max over the grid) of the frequency ratios and of p/ω₁, "
                     "Figs 3–4 and the variants of the text",
            "markdown": "\n".join(rows)}


# ---- the paper's statements beside ours ---------------------------------------------------

_AR_LABEL_SHORT = "h*₁/B"


def _comparison(main: dict) -> dict:
    """By base: where the shear building's ratios exceed the flexural one's (modes 1, 2,
    :func:`_crossing`) and how much each ratio changes over the grid (:func:`_spread`)."""
    checks = {}
    for base in BASES:
        checks[base] = {
            "mode1": _crossing(main[base]["shear"], main[base]["flexural"], 0),
            "mode2": _crossing(main[base]["shear"], main[base]["flexural"], 1),
            "spread": {k: {"mode1": _spread(main[base][k], 0), "mode2": _spread(main[base][k], 1)}
                       for k in KINDS},
        }
    return checks


def _cross_text(c) -> str:
    """Which building's ratio is the higher, in words (aspect ratio written h*₁/B)."""
    if c["shear_higher_everywhere"]:
        return "shear higher everywhere"
    if c["flexural_higher_everywhere"]:
        return "flexural higher everywhere"
    x = c["crossing_aspect_ratio"]
    return (f"shear higher below {_AR_LABEL_SHORT} ≈ {_fmt(x, 1)} (depending on T₁), "
            f"flexural higher above; "
            f"shear higher on {c['fraction_of_grid_shear_higher']:.0%} of the grid")


def _claim(key, base, statement, paper, ours, agrees) -> dict:
    """One row of the statements table: the paper's statement and value, ours, agreement."""
    return {"key": key, "base": base, "paper": statement, "paper_value": paper, "ours": ours,
            "agrees": agrees}


def _foundation_range_claims(rf_: dict) -> list[dict]:
    """Fig 3's maxima of ω₁*/ω₁, ω₂*/ω₂ and its span of p/ω₁ beside the paper's
    (``rf_``: the ranges of the 10-story foundation setup)."""
    claims = []
    v = rf_["flexural"]["omega1_ratio"][1]
    claims.append(_claim("fdn_omega1_flexural_max", "foundation", "ω₁* up to about 4× ω₁ (flexural)", "≈ 4",
                         f"max {v:.2f}", "yes" if 3.5 <= v <= 4.6 else "no"))
    v = rf_["shear"]["omega2_ratio"][1]
    claims.append(_claim("fdn_omega2_shear_max", "foundation", "ω₂* can be 60 % above ω₂ (shear)", "1.6",
                         f"max {v:.2f}", "yes" if 1.5 <= v <= 1.7 else "no"))
    v = rf_["flexural"]["omega2_ratio"][1]
    claims.append(_claim("fdn_omega2_flexural_max", "foundation", "ω₂* more than doubled (flexural)", "> 2",
                         f"max {v:.2f}", "yes" if v > 2.0 else "no"))
    v = rf_["shear"]["p_over_omega1"] + rf_["flexural"]["p_over_omega1"]
    v = [min(v), max(v)]
    claims.append(_claim("fdn_p_over_omega1", "foundation", "p/ω₁ spans 0.05–0.4", "0.05–0.4", _fmt(v, 3),
                         "yes" if abs(v[0] - 0.05) < 0.015 and abs(v[1] - 0.4) < 0.05 else "no"))
    return claims


def _foundation_shape_claims(check: dict) -> list[dict]:
    """Fig 3's shape beside the paper's words: which building's ratios are higher, their
    insensitivity to T₁ and their plateau at large h*₁/B (``check``: the foundation's
    :func:`_comparison`)."""
    claims = []
    cf1, cf2 = check["mode1"], check["mode2"]
    sp_f = check["spread"]
    claims.append(_claim(
        "fdn_flexural_higher", "foundation", "ratios much higher for the flexural building (both modes)",
        "flexural > shear", f"ω₁*: {_cross_text(cf1)}; ω₂*: {_cross_text(cf2)}",
        "yes" if cf1["flexural_higher_everywhere"] and cf2["flexural_higher_everywhere"]
        else "partly (not at small aspect ratios)"))
    vT = max(sp_f[k][m]["max_relative_change_along_period"] for k in KINDS for m in ("mode1", "mode2"))
    claims.append(_claim(
        "fdn_period_insensitive", "foundation", "ratios almost identical for typical p/ω₁ (i.e. over T₁)",
        "nearly independent of T₁", f"≤ {vT:.0%} change over T₁ = 0.4–4 s at any h*₁/B",
        "yes" if vT < 0.1 else "no"))
    plateau = {k: {m: sp_f[k][m]["relative_change_last_quarter_of_aspect_ratio"] for m in ("mode1", "mode2")}
               for k in KINDS}
    q_from = sp_f["shear"]["mode1"]["last_quarter_from"]
    worst = max(v for k in KINDS for v in plateau[k].values())
    claims.append(_claim(
        "fdn_plateau", "foundation", "ratios reach a plateau for very slender buildings", "plateau",
        f"change from h*₁/B = {q_from:.1f} to 20: shear {plateau['shear']['mode1']:.1%} / "
        f"{plateau['shear']['mode2']:.1%}, flexural {plateau['flexural']['mode1']:.1%} / "
        f"{plateau['flexural']['mode2']:.1%} (ω₁* / ω₂*)",
        "yes" if worst < 0.03
        else "shear yes; flexural still rising" if max(plateau["shear"].values()) < 0.03
        else "no"))
    return claims


def _podium_claims(rp_: dict, check: dict) -> list[dict]:
    """Fig 4 beside the paper: the spans of ω₁*/ω₁, ω₂*/ω₂ and p/ω₁, whether T₁ (p/ω₁)
    matters more than H/B, and which building's ratios are higher (``rp_``: the ranges of
    the 10-story podium setup; ``check``: the podium's :func:`_comparison`)."""
    claims = []
    v1 = rp_["shear"]["omega1_ratio"] + rp_["flexural"]["omega1_ratio"]
    v1 = [min(v1), max(v1)]
    claims.append(_claim("pod_omega1", "podium", "ω₁* is 10 %–60 % above ω₁", "1.1–1.6",
                         f"{_fmt(v1)} (shear {_fmt(rp_['shear']['omega1_ratio'])}, flexural "
                         f"{_fmt(rp_['flexural']['omega1_ratio'])})",
                         "yes" if v1[0] >= 1.05 and v1[1] <= 1.7 else "partly (shear building up to "
                         f"{rp_['shear']['omega1_ratio'][1]:.2f})"))
    v2 = rp_["shear"]["omega2_ratio"] + rp_["flexural"]["omega2_ratio"]
    v2 = [min(v2), max(v2)]
    claims.append(_claim("pod_omega2", "podium", "ω₂* is about 10 %–30 % above ω₂", "1.1–1.3", _fmt(v2),
                         "yes" if v2[0] >= 1.05 and v2[1] <= 1.35 else "no"))
    vp = rp_["shear"]["p_over_omega1"] + rp_["flexural"]["p_over_omega1"]
    vp = [min(vp), max(vp)]
    claims.append(_claim("pod_p_over_omega1", "podium", "p/ω₁ spans 0.12–1.2", "0.12–1.2", _fmt(vp, 3),
                         "yes" if abs(vp[0] - 0.12) < 0.02 and abs(vp[1] - 1.2) < 0.1 else "no"))
    sp_p = check["spread"]
    aT = np.mean([sp_p[k]["mode1"]["mean_relative_change_along_period"] for k in KINDS])
    aA = np.mean([sp_p[k]["mode1"]["mean_relative_change_along_aspect_ratio"] for k in KINDS])
    claims.append(_claim("pod_p_dominates", "podium", "p/ω₁ matters more than H/B for ω₁*/ω₁",
                         "T₁ (p/ω₁) dominant",
                         f"mean change of ω₁*/ω₁ over T₁: {aT:.0%}; over H/B: {aA:.0%}",
                         "yes" if aT > aA else "no"))
    cp1, cp2 = check["mode1"], check["mode2"]
    claims.append(_claim(
        "pod_flexural_higher", "podium", "the foundation's conclusions hold (flexural ratios higher)",
        "flexural > shear", f"ω₁*: {_cross_text(cp1).replace(_AR_LABEL_SHORT, 'H/B')}; "
                            f"ω₂*: {_cross_text(cp2).replace(_AR_LABEL_SHORT, 'H/B')}",
        "yes" if cp1["flexural_higher_everywhere"] and cp2["flexural_higher_everywhere"]
        else "ω₂* yes; ω₁* no" if cp2["flexural_higher_everywhere"] else "no"))
    return claims


def _variant_claims(ranges: dict) -> list[dict]:
    """The variants of the text beside the paper's "same conclusions": the podium's ω₂*
    over all its variants, the foundation's maxima at 5, 10 and 15 stories."""
    claims = []
    pv = [ranges["podium"][vid][k]["omega2_ratio"] for vid, _, _ in VARIANTS["podium"] for k in KINDS]
    pv = [min(x[0] for x in pv), max(x[1] for x in pv)]
    claims.append(_claim("pod_variants_omega2", "podium",
                         "same conclusions for γ = 1, 20, η = 5, 20, 5 and 15 stories",
                         "ω₂* +10–30 %", f"ω₂*/ω₂ over all variants {_fmt(pv)}",
                         "yes" if pv[0] >= 1.03 and pv[1] <= 1.4 else "partly"))
    fv = {vid: (ranges["foundation"][vid]["flexural"]["omega1_ratio"][1],
                ranges["foundation"][vid]["shear"]["omega2_ratio"][1])
          for vid, _, _ in VARIANTS["foundation"]}
    claims.append(_claim("fdn_variants", "foundation", "same conclusions for 5 and 15 stories",
                         "as for 10 stories",
                         "; ".join(f"{vid[1:]} stories: max ω₁*/ω₁ flexural {a:.2f}, max ω₂*/ω₂ shear {b:.2f}"
                                   for vid, (a, b) in fv.items()),
                         "see values"))
    return claims


def _claims_table(claims: list[dict]) -> dict:
    """The table of the paper's statements beside ours."""
    rows = ["| base | the paper says | paper | ours | agrees? |", "|---|---|---|---|---|"]
    for c in claims:
        rows.append(f"| {c['base']} | {c['paper']} | {c['paper_value']} | {c['ours']} | {c['agrees']} |")
    return {"title": "§3: the paper's statements beside our computation", "markdown": "\n".join(rows)}


# ---- notes ------------------------------------------------------------------------------

_FREQUENCY_NOTE = (
    "Frequencies come from the undamped rocking-phase matrices (DESIGN.md §1 note 7), solved by the "
    "secular equation (Eq 28 / Eq 30); each uplifted ω*_n lies between ω_n and ω_(n+1), "
    "so ω₁*/ω₁ < ω₂/ω₁ "
    "(≈ 2.98 for a 10-story shear building, ≈ 6.3 for a flexural one): the shear building's ω₁*/ω₁ is "
    "capped lower, which is why it saturates near 2.8.")
"""Where the frequencies come from, and why the shear building's ω₁*/ω₁ saturates."""


def _differences_note(checks: dict, ranges: dict) -> str:
    """Where we differ from the paper: the foundation's crossings of the shear and
    flexural ratios, the podium's shear ω₁*/ω₁."""
    cf1, cf2 = checks["foundation"]["mode1"], checks["foundation"]["mode2"]
    rp_ = ranges["podium"]["N10"]
    return (
        f"Where we differ from the paper. On the foundation the flexural building's ratios are not higher "
        f"everywhere: ω₁*/ω₁ of the shear building is the larger for h*₁/B below "
        f"{_fmt(cf1['crossing_aspect_ratio'], 1) if cf1['crossing_aspect_ratio'] else '—'} and ω₂*/ω₂ for "
        f"h*₁/B below {_fmt(cf2['crossing_aspect_ratio'], 1) if cf2['crossing_aspect_ratio'] else '—'} "
        f"(pink dotted line in Fig 3). On the podium the shear building's ω₁*/ω₁ reaches "
        f"{rp_['shear']['omega1_ratio'][1]:.2f} (the paper's +10–60 % fits the flexural building, "
        f"{_fmt(rp_['flexural']['omega1_ratio'])}) and is above the flexural one's everywhere; only ω₂* "
        f"follows the foundation's ordering there.")
