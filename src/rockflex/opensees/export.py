"""Export a building on a rocking foundation or podium as a runnable OpenSeesPy script.

:func:`export_opensees` writes a self-contained Python script (it needs only
``openseespy``, not rockflex) of the same system that rockflex integrates: the same
floor masses, the same lateral stiffness ``k_s``, the same modal damping, a rigid
foundation (half width B, base mass ``m_b``) or a podium (``N_c`` rigid columns of
half height H and half width B, column mass ``m_c``, a rigid cap of mass ``m_b``),
gravity, no sliding — and, where rockflex has a rigid ground and an impact map (VVEL for
the foundation, Housner's restitution ``r`` for the podium) and an exact event-driven
integrator, OpenSees has vertical elastic-no-tension contact springs (damped while in
contact, by default) and Newmark's average-acceleration rule (HHT for the podium) at a
step chosen from the contact springs. ``docs/opensees.md`` says what is the same, what is not, and what the
differences amount to.

The script is ``script.py`` beside this module: a runnable, linted OpenSeesPy module
(shipped holding an example system) that is read as text, never imported;
:func:`model_script` replaces the lines between its two MODEL marker lines with the
system's numbers. Its docstring describes the model node by node.

Kinematics are rockflex's (small rotations, floors lumped on the centre line, an axially
rigid superstructure; DESIGN.md §1): with ``x_i`` the absolute horizontal displacement of
floor ``i`` and θ the base (or column) rotation, the floor displacement relative to the
base (or cap) is ``u_i = x_i + l_i θ``, ``l_i = h_i`` (foundation) or ``2H`` (podium: the
cap translates with the column tops). ``k_s`` and ``c_s = m Φ diag(2ζω_n) Φᵀ m`` act on
``u`` exactly, for any building kind, by the identity
``(x + lθ)ᵀ A (x + lθ) = Σ_i d_i (x_i + l_i θ)² + xᵀ P x`` with ``d_i = (A l)_i / l_i``
and ``P = A − diag(d)``: one ``twoNodeLink`` per floor measuring ``u_i`` (``frame_links``)
and a network of ``zeroLength`` springs on ``x`` (``x_links``).

Usage of the script::

    python model.py                              # fixed-base eigen analysis
    {"periods": [...]}
    python model.py --record FILE [--scale S] [--dt DT] [--converge TOL] [--units g|m/s2]
                    [--record-dt DT] [--duration T]
    {"theta_max": ..., "roof_displacement_max": ..., "dt": ..., "seconds": ..., ...}

``theta_max`` is the peak |base (column) rotation| [rad], ``roof_displacement_max`` the
peak |top-floor displacement relative to the base (cap), in the rotated frame| [m] (the
definitions of :class:`rockflex.simulate.Response`), ``dt`` the analysis step [s] and
``seconds`` the wall time of the transient analysis.
"""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from importlib.resources import files
from pathlib import Path

import numpy as np

from .. import validate
from ..constants import G
from ..errors import InputError
from ..io.records import Record
from ..model.gravity import elastic_building, geometric_stiffness, with_gravity
from ..model.rocking import Foundation, Podium, RockingSystem

__all__ = ["export_opensees", "model_script", "opensees_model", "write_record", "run_model",
           "GRAVITY", "DAMPING", "CONTACT_RATIO", "CONTACT_DAMPING", "PODIUM_CONTACT_DAMPING"]

GRAVITY = ("linearized", "p-delta")
"""``gravity`` options: rockflex's linearized overturning term, or story-by-story P-Δ."""

DAMPING = ("links", "modal")
"""``damping`` options: rockflex's ``c_s`` on the deformations (exact), or OpenSees'
``modalDamping`` on the modes of the model at rest on its contact springs."""

CONTACT_DAMPING = 1.0
"""Default damping ratio of the vertical contact mode, acting only in contact: the
impact is then (nearly) perfectly plastic vertically, as VVEL is (docs/opensees.md)."""

PODIUM_CONTACT_DAMPING = 0.1
"""Default contact damping ζ_c of a podium. Housner's impact (rockflex's restitution r)
loses the energy that goes into the contact springs' vibration when the new pivots
close; a light damping removes it, and in free rocking the damped springs then give
r_eff = 0.918 against rockflex's 0.918 (ζ_c = 1 gives 0.909: its dashpots also hold
the old pivots back as they open). docs/opensees.md §3 has the measurements."""

CONTACT_RATIO = 20.0
"""Default nominal frequency of rocking on the contact springs, as a multiple of the
fundamental fixed-base frequency ω_1: ``k_c = (Σ m_i h_i² (R ω_1)² + L_0^r g) / (2 B²)``
(see docs/opensees.md for the contact-stiffness study that chose it)."""

_LINK_TOL = 1e-13     # links below this fraction of the largest entry are left out

_SCRIPT = "script.py"
"""The exported script, package data of ``rockflex.opensees``: a runnable OpenSeesPy
module whose numbers sit between the two marker lines below (an example system as
shipped); :func:`model_script` replaces them."""
_MODEL_BEGIN = "# --- MODEL: begin (export_opensees replaces the lines down to the end marker) ---"
_MODEL_END = "# --- MODEL: end ---"


def _rocking_system(system) -> RockingSystem:
    if not isinstance(system, RockingSystem):
        raise InputError("system", "must be a rockflex rocking system (see rockflex.load_system)")
    if not isinstance(system, (Foundation, Podium)):
        raise InputError("base.kind",
                         f"the OpenSees export supports foundations and podiums, not a {system.kind}")
    return system


def _vertical_chain_frequency(k: float, m_column: float, m_cap: float) -> float:
    """Lowest frequency [rad/s] of ground –2k– columns (``m_column``) –2k– cap
    (``m_cap``): the podium standing on its contact springs, vertically. Written so
    that massless columns give ``√(k / m_cap)``."""
    a, b, c = m_column * m_cap, (4.0 * m_cap + 2.0 * m_column) * k, 4.0 * k * k
    return math.sqrt(2.0 * c / (b + math.sqrt(max(b * b - 4.0 * a * c, 0.0))))


def _pairs(matrix: np.ndarray) -> dict[tuple[int, int], float]:
    """``{(i, j): value}`` with ``i < j`` (floors 1…N, 0 = ground) such that
    ``matrix = Σ value (e_i − e_j)(e_i − e_j)ᵀ`` (``e_0 = 0``): a network of springs (or
    dashpots) between floors and from each floor to the ground."""
    a = np.asarray(matrix, dtype=float)
    n = a.shape[0]
    scale = float(np.abs(a).max()) or 1.0
    out = {}
    for i in range(n):
        ground = float(a[i].sum())
        if abs(ground) > _LINK_TOL * scale:
            out[(0, i + 1)] = ground
        for j in range(i + 1, n):
            if abs(a[i, j]) > _LINK_TOL * scale:
                out[(i + 1, j + 1)] = float(-a[i, j])
    return out


def _rotated_frame_network(matrix: np.ndarray, heights: np.ndarray, extra: np.ndarray | None = None):
    """Split the quadratic form ``(x + hθ)ᵀ A (x + hθ)`` of the rotated-frame
    displacements ``u = x + hθ`` (``x`` absolute floor displacements, θ the base
    rotation) into

    * ``d_i (x_i + h_i θ)²`` with ``d_i = (A h)_i / h_i`` — one link from the base to
      floor ``i`` measuring ``u_i`` (the base's rotation is its lever), and
    * ``xᵀ P x`` with ``P = A − diag(d)`` (plus ``extra``, a matrix on ``x`` alone) — a
      network of horizontal springs between floors and to the ground.

    The sum is exact: ``Σ d_i h_i x_i = (A h)ᵀ x`` and ``Σ d_i h_i² = hᵀ A h``.
    """
    a = np.asarray(matrix, dtype=float)
    d = (a @ heights) / heights
    d[np.abs(d) <= _LINK_TOL * (float(np.abs(a).max()) or 1.0)] = 0.0
    p = a - np.diag(d)
    if extra is not None:
        p = p + extra
    return d, _pairs(p)


def _option(name: str, value, allowed) -> str:
    if value not in allowed:
        raise InputError(name, f"must be one of {', '.join(allowed)}, got {value!r}")
    return value


def _nonnegative(name: str, value) -> float:
    x = validate.number(name, value)
    if x < 0.0:
        raise InputError(name, f"must be a finite number >= 0, got {value!r}")
    return x


def opensees_model(system: RockingSystem, *, contact_stiffness: float | None = None,
                   contact_ratio: float = CONTACT_RATIO, contact_damping: float | None = None,
                   gravity: str | None = None, damping: str = "links") -> dict:
    """The numbers of the exported model (what :func:`model_script` writes as ``MODEL``).

    Parameters
    ----------
    system : a :class:`~rockflex.rocking.Foundation` or a :class:`~rockflex.rocking.Podium`
        (any building: shear, flexural, frame or custom ``k_s``).
    contact_stiffness : stiffness of each contact spring [N/m] (foundation: one under
        each pivot; podium: one at each corner, bottom and top, for all the columns
        together); default from ``contact_ratio``.
    contact_ratio : frequency of rocking on the springs over ω_1 (default
        :data:`CONTACT_RATIO`): ``k_c = (I_h (R ω_1)² + K_θ) / (2 B²)`` (foundation,
        ``I_h = Σ m_i h_i²``, ``K_θ = L_0^r g``) or ``/ (4 B²)`` (podium, with the springs
        at both ends of the columns, ``I_h = N_c m_c (H² + R²/3) + 4 H² (m_b + Σ m_i)``,
        ``K_θ = M_θ g H``).
    contact_damping : ζ_c of the vertical contact mode, acting only while a spring is in
        contact (default :data:`CONTACT_DAMPING` for a foundation,
        :data:`PODIUM_CONTACT_DAMPING` for a podium; 0 is elastic contact).
    gravity : "linearized" (rockflex's ``−K_θ θ``, ``gravity="none"``) or "p-delta" (story
        P-Δ on the absolute drifts: rockflex's ``gravity="p-delta"``); default: as the
        system's ``gravity``. The script's periods, ``c_s`` and θ_ov are those of the
        rockflex system with the matching option.
    damping : "links" (rockflex's ``c_s``, exact) or "modal" (OpenSees ``modalDamping``).

    Returns
    -------
    dict of plain numbers, lists and strings (SI units), the ``MODEL`` of the script.
    """
    s = _rocking_system(system)
    if gravity is None:
        gravity = "p-delta" if s.gravity == "p-delta" else "linearized"
    gravity = _option("gravity", gravity, GRAVITY)
    # the rockflex model it matches: modes, c_s and θ_ov under gravity with P-Δ; the links
    # take the elastic k_s and add the geometric stiffness themselves (−k_G on the absolute
    # floor displacements, model.gravity.geometric_stiffness)
    s = with_gravity(s, "p-delta" if gravity == "p-delta" else "none")
    k_elastic = elastic_building(s.building).stiffness
    damping = _option("damping", damping, DAMPING)
    is_podium = isinstance(s, Podium)
    if contact_damping is None:
        contact_damping = PODIUM_CONTACT_DAMPING if is_podium else CONTACT_DAMPING
    zc = _nonnegative("contact_damping", contact_damping)
    b = s.building
    m, h = b.mass, b.heights
    w = b.modes.frequencies
    K_theta = s.rocking_stiffness
    if is_podium:
        B, H, nc, mc, mb = s.column_half_width, s.column_half_height, s.columns, s.column_mass, s.cap_mass
        I_h = nc * mc * (H**2 + s.R**2 / 3.0) + 4.0 * H**2 * (mb + b.total_mass)
        springs_B2 = 4.0 * B**2            # rotational stiffness of the column per unit k_c
    else:
        B = s.half_width
        I_h = float(m @ h**2)
        springs_B2 = 2.0 * B**2
    if contact_stiffness is None:
        ratio = _nonnegative("contact_ratio", contact_ratio)
        if ratio <= 0.0:
            raise InputError("contact_ratio", f"must be positive, got {contact_ratio!r}")
        kc = (I_h * (ratio * w[0]) ** 2 + K_theta) / springs_B2
    else:
        kc = _nonnegative("contact_stiffness", contact_stiffness)
        ratio = None
    if kc * springs_B2 <= K_theta:
        need = "4 k_c B² > M_θ g H" if is_podium else "2 k_c B² > L_0 g"
        raise InputError("contact_stiffness", f"{kc:.6g} N/m is too soft: the base would be unstable on its "
                         f"springs under gravity (need {need}, k_c > {K_theta / springs_B2:.6g} N/m)")
    pdelta = -geometric_stiffness(m, h) if gravity == "p-delta" else None
    if is_podium:
        # u = x + 2H θ ι (the cap moves by −2H θ): the same split with the lever 2H for
        # every floor; the story P-Δ is on the drifts relative to the cap, i.e. on u
        lever = np.full(b.stories, 2.0 * H)
        dk, pk = _rotated_frame_network(k_elastic if pdelta is None else k_elastic + pdelta, lever)
    else:
        lever = h
        dk, pk = _rotated_frame_network(k_elastic, h, pdelta)
    if damping == "links":
        dc, pc = _rotated_frame_network(b.damping_matrix, lever)
    else:
        dc, pc = np.zeros_like(dk), {}
    frame_links = [[i + 1, float(dk[i]), float(dc[i])] for i in range(b.stories)
                   if dk[i] != 0.0 or dc[i] != 0.0]
    x_links = [[i, j, pk.get((i, j), 0.0), pc.get((i, j), 0.0)] for i, j in sorted(set(pk) | set(pc))]
    head = {"description": "", "base": s.kind, "g": G, "mass": m.tolist(), "heights": h.tolist(),
            "damping_ratio": b.damping}
    if is_podium:
        mt = b.total_mass + mb + nc * mc
        vertical = _vertical_chain_frequency(kc, nc * mc, mb + b.total_mass)
        head["description"] = (f"{b.kind} building, {b.stories} stories, T_1 = {b.modes.periods[0]:.6g} s, "
                               f"zeta = {b.damping:g}, on a rocking podium of {nc} columns, "
                               f"H = {H:.6g} m, B = {B:.6g} m, H/B = {s.aspect_ratio:.6g}")
        base = {"half_width": B, "column_half_height": H, "columns": nc, "column_mass": mc, "cap_mass": mb,
                "M_theta": s.M_theta, "restitution": s.restitution}
    else:
        mt = s.total_mass
        vertical = math.sqrt(2.0 * kc / mt)
        head["description"] = (f"{b.kind} building, {b.stories} stories, T_1 = {b.modes.periods[0]:.6g} s, "
                               f"zeta = {b.damping:g}, on a rocking foundation, B = {B:.6g} m, "
                               f"h*_1/B = {s.aspect_ratio:.6g}")
        base = {"half_width": B, "base_mass": s.mass, "L0": s.L0}
    return {
        **head,
        **base,
        "frame_links": frame_links,
        "x_links": x_links,
        "contact_stiffness": kc,
        "contact_ratio": ratio,
        "contact_damping": zc,
        "contact_frequency": vertical,
        "contact_rocking_frequency": math.sqrt((kc * springs_B2 - K_theta) / I_h),
        "gravity": gravity,
        "damping": damping,
        "rocking_stiffness": K_theta,
        "total_mass": mt,
        "resisting_moment": s.resisting_moment,
        "overturning_angle": s.overturning_angle,
        "rockflex_periods": b.modes.periods.tolist(),
        "stiffness": k_elastic.tolist(),
    }


def model_script(system: RockingSystem, **options) -> str:
    """The text of the OpenSeesPy script of ``system`` (options as in
    :func:`opensees_model`): ``script.py`` of this package with the lines between its
    MODEL markers replaced by ``system``'s numbers."""
    from ..version import __version__
    model = opensees_model(system, **options)
    head, tail = _script_parts()
    block = (f"# Written by rockflex {__version__} (rockflex.opensees.export_opensees).\n"
             f"MODEL = {_literal(model)}\n")
    return head + block + tail


def _script_parts() -> tuple[str, str]:
    """``script.py`` split around its MODEL block: the text up to and including the
    begin marker's line, and from the end marker's line on. The script is only read as
    text, never imported (it imports openseespy)."""
    text = files(__package__).joinpath(_SCRIPT).read_text(encoding="utf-8")
    begin, end = _MODEL_BEGIN + "\n", _MODEL_END + "\n"
    if text.count(begin) != 1 or text.count(end) != 1 or text.index(begin) > text.index(end):
        raise RuntimeError(f"rockflex/opensees/{_SCRIPT} must hold each MODEL marker line once, "
                           "begin before end")
    head, rest = text.split(begin)
    return head + begin, end + rest.split(end)[1]


def _literal(model: dict) -> str:
    """``model`` as a Python literal: one key a line, rows of tables one a line."""
    def value(v):
        return "None" if v is None else json.dumps(v)
    lines = ["{"]
    for key, v in model.items():
        if isinstance(v, list) and v and isinstance(v[0], list):
            lines.append(f"    {json.dumps(key)}: [")
            lines += [f"        {value(row)}," for row in v]
            lines.append("    ],")
        else:
            lines.append(f"    {json.dumps(key)}: {value(v)},")
    lines.append("}")
    return "\n".join(lines)


def export_opensees(system: RockingSystem, path, **options) -> Path:
    """Write a runnable OpenSeesPy script of ``system`` to ``path``.

    Parameters
    ----------
    system : a :class:`~rockflex.rocking.Foundation` or :class:`~rockflex.rocking.Podium`
        (any building kind)
    path : where to write the script (``.py``)
    **options : ``contact_stiffness`` [N/m], ``contact_ratio``, ``contact_damping``
        (ζ_c), ``gravity`` ("linearized" | "p-delta"), ``damping`` ("links" | "modal");
        see :func:`opensees_model`.

    Returns
    -------
    The path written. ``python PATH`` prints the fixed-base periods as JSON;
    ``python PATH --record FILE [--scale S] [--dt DT]`` runs the time history and prints
    ``theta_max`` [rad], ``roof_displacement_max`` [m], ``dt`` [s] and ``seconds`` as
    JSON (the step is chosen from the contact springs unless ``--dt`` is given).
    """
    text = model_script(system, **options)      # validate before touching the file system
    path = Path(path)
    try:
        path.write_text(text)
    except OSError as exc:
        raise InputError("out", f"cannot write {path}: {exc.strerror or exc}") from None
    return path


def write_record(record: Record, path) -> Path:
    """Write ``record`` as two-column text (time [s], acceleration [g]) that both
    :func:`rockflex.read_record` and the exported script read back."""
    if not isinstance(record, Record):
        raise InputError("record", "must be a rockflex Record")
    path = Path(path)
    data = np.column_stack([record.time, record.acceleration / G])
    header = f"{record.name or 'record'}: time [s], ground acceleration [g] (g = {G} m/s^2)"
    np.savetxt(path, data, fmt="%.17g", header=header)
    return path


def run_model(script, record=None, *, scale: float = 1.0, dt: float | None = None,
              units: str = "g", record_dt: float | None = None, duration: float | None = None,
              converge: float | None = None, python: str | None = None,
              timeout: float | None = None) -> dict:
    """Run an exported script in a subprocess and return its JSON output.

    Parameters
    ----------
    script : path of the exported model
    record : record file (PEER ``.AT2``, or text: two columns time [s] / acceleration,
        or one column with ``record_dt``), or ``None`` for the fixed-base eigen analysis
    scale : factor on the record;  dt : analysis time step [s] (default: the script's
        automatic step, from the record's and the contact springs')
    converge : halve the step until θ_max and the roof displacement change by less than
        this (relative); the output then has ``converged`` and ``dt_history``
    units : "g" or "m/s2";  record_dt : time step of a one-column record [s]
    duration : analyse only the first ``duration`` seconds of the record
    python : interpreter (default this one);  timeout : [s]

    Returns
    -------
    The script's JSON: ``{"periods": [...]}`` [s], or ``theta_max`` [rad],
    ``roof_displacement_max`` [m], ``seconds`` and the other keys of a time history.
    Raises ``RuntimeError`` (with the end of the script's stderr) if the script fails.
    """
    cmd = [python or sys.executable, str(script)]
    if record is not None:
        cmd += ["--record", str(record), "--scale", repr(float(scale)), "--units", units]
        if dt is not None:
            cmd += ["--dt", repr(float(dt))]
        if record_dt is not None:
            cmd += ["--record-dt", repr(float(record_dt))]
        if duration is not None:
            cmd += ["--duration", repr(float(duration))]
        if converge is not None:
            cmd += ["--converge", repr(float(converge))]
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    lines = [line for line in proc.stdout.splitlines() if line.startswith("{")]
    if proc.returncode != 0 or not lines:
        tail = "\n".join(proc.stderr.strip().splitlines()[-5:])
        raise RuntimeError(f"{' '.join(cmd)} failed (exit {proc.returncode}): {tail}")
    return json.loads(lines[-1])
