"""Export a building on a rocking foundation as a runnable OpenSeesPy script.

:func:`export_opensees` writes a self-contained Python script (it needs only
``openseespy``, not rockflex) of the same system that rockflex integrates: the same
floor masses, the same lateral stiffness ``k_s``, the same modal damping, a rigid
foundation of half width B with the base mass ``m_b``, gravity, horizontal restraint of
the base — and, where rockflex has a rigid ground, a perfectly plastic impact (VVEL) and
an exact event-driven integrator, OpenSees has two vertical elastic-no-tension contact
springs at the pivots (damped while in contact, by default) and Newmark's
average-acceleration rule. ``docs/opensees.md``
says what is the same, what is not, and what the differences amount to.

The exported model (2D, ``ndm = 2``, ``ndf = 3``, SI units)
------------------------------------------------------------
Kinematics are rockflex's (small rotations, floors lumped on the centre line, an axially
rigid superstructure; DESIGN.md §1): with ``x_i`` the absolute horizontal displacement of
floor ``i``, θ the base rotation and ``y_b`` the vertical displacement of the base
centre, the floor displacement relative to the base in the rotated frame is
``u_i = x_i + h_i θ`` and every floor moves vertically with ``y_b``.

* Base centre node at (0, 0): horizontal DOF fixed (no sliding); ``y_b`` carries the
  vertical mass of everything, ``m_t = Σ m_i + m_b``; θ has no mass of its own. The
  rocking inertia ``I_θ = Σ m_i (h_i² + B²) + m_b B²`` then comes from the masses
  themselves: ``Σ m_i h_i²`` from the floors' horizontal masses, ``m_t B²`` from
  ``y_b = ∓B θ`` while the base pivots.
* Floor ``i``: a node at (0, h_i), horizontal mass ``m_i``, only ``x_i`` free.
* Lateral stiffness ``k_s`` and damping ``c_s = m Φ diag(2ζω_n) Φᵀ m`` (rockflex's
  modal damping, ζ in every fixed-base mode), exactly, for any building kind, by the
  identity ``(x + hθ)ᵀ A (x + hθ) = Σ_i d_i (x_i + h_i θ)² + xᵀ P x`` with
  ``d_i = (A h)_i / h_i`` and ``P = A − diag(d)``:
  ``frame_links`` — one ``twoNodeLink`` from the base to each floor, shear with the shear
  point at the base (``-shearDist 1``), which measures ``u_i`` (the base's rotation is its
  lever), material ``Elastic(d^k_i, d^c_i)``; ``x_links`` — ``zeroLength`` springs and
  dashpots between floors and to the ground (through "shadow" nodes at (0, 0) that copy
  each floor's ``x``), ``P = Σ p_ij (e_i − e_j)(e_i − e_j)ᵀ + Σ p_i0 e_i e_iᵀ``. Some
  entries are negative (legal in OpenSees); the assembled matrices are exactly ``k_s``
  and ``c_s`` acting on ``u``, so a rigid rotation strains and damps nothing and the
  rocking is undamped, as in rockflex (``damping="links"``). ``damping="modal"`` uses
  OpenSees' ``modalDamping`` on the modes of the model at rest instead, which also damps
  the rocking (docs/opensees.md).
* Contact: under each pivot (±B, 0) a vertical elastic-no-tension spring of stiffness
  ``k_c``: a ``twoNodeLink`` from a fixed ground node to the base centre with its shear
  point at the pivot (``-shearDist 0``), so it measures ``y_b ± B θ`` (material ``ENT``,
  or its mirror image for the right pivot). ``contact_damping`` ζ_c > 0 adds stiffness-
  proportional damping on the last committed tangent of these springs — it acts only
  while a spring is in contact, i.e. at impacts (ζ_c of the vertical contact mode
  ``√(2 k_c / m_t)``); ζ_c ≈ 1 makes the impact perfectly plastic vertically, which is
  what VVEL is.
* Gravity: the load ``−m_t g`` on the base, applied statically before the record (it
  gives the resisting moment ``m_t g B`` through the springs). The linearized overturning
  term of rockflex (``−L_0^r g θ``) is a rotational spring of stiffness ``−L_0^r g``
  under the base (``gravity="linearized"``, rockflex's model); or, with
  ``gravity="p-delta"``, the geometric stiffness of the gravity loads story by story
  (``−N_j/Δh_j`` on ``x_j − x_{j−1}``): the consistent linearization, which adds the story
  P-Δ and the θ–u coupling that rockflex leaves out.
* Analysis: Newmark average acceleration, Newton, ``NormUnbalance``; ``Transformation``
  constraints. Peaks come from envelope recorders.

Usage of the script::

    python model.py                              # fixed-base eigen analysis
    {"periods": [...]}
    python model.py --record FILE [--scale S] [--dt DT] [--units g|m/s2] [--record-dt DT] [--duration T]
    {"theta_max": ..., "roof_displacement_max": ..., "seconds": ..., ...}

``--dt`` is the analysis time step (default: the record's); the record is linear between
its samples, as in rockflex; ``--duration T`` analyses its first T seconds only.
``theta_max`` is the peak |base rotation| [rad], ``roof_displacement_max`` the peak
|top-floor displacement relative to the base, in the rotated frame| [m] (the definitions
of :class:`rockflex.simulate.Response`), ``seconds`` the wall time of the transient
analysis.
"""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from ..errors import InputError
from .. import validate
from ..constants import G
from ..io.records import Record
from ..model.rocking import Foundation, RockingSystem

__all__ = ["export_opensees", "model_script", "opensees_model", "write_record", "run_model",
           "GRAVITY", "DAMPING", "CONTACT_RATIO", "CONTACT_DAMPING"]

GRAVITY = ("linearized", "p-delta")
"""``gravity`` options: rockflex's linearized overturning term, or story-by-story P-Δ."""

DAMPING = ("links", "modal")
"""``damping`` options: rockflex's ``c_s`` on the deformations (exact), or OpenSees'
``modalDamping`` on the modes of the model at rest on its contact springs."""

CONTACT_DAMPING = 1.0
"""Default damping ratio of the vertical contact mode, acting only in contact: the
impact is then (nearly) perfectly plastic vertically, as VVEL is (docs/opensees.md)."""

CONTACT_RATIO = 20.0
"""Default nominal frequency of rocking on the contact springs, as a multiple of the
fundamental fixed-base frequency ω_1: ``k_c = (Σ m_i h_i² (R ω_1)² + L_0^r g) / (2 B²)``
(see docs/opensees.md for the contact-stiffness study that chose it)."""

_LINK_TOL = 1e-13     # links below this fraction of the largest entry are left out


def _foundation(system) -> Foundation:
    if not isinstance(system, RockingSystem):
        raise InputError("system", "must be a rockflex rocking system (see rockflex.load_system)")
    if not isinstance(system, Foundation):
        raise InputError("base.kind", f"the OpenSees export supports rocking foundations only, not a {system.kind}")
    return system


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


def _p_delta(mass: np.ndarray, heights: np.ndarray) -> np.ndarray:
    """Geometric stiffness of the gravity loads on the absolute floor displacements:
    ``−Σ_j (N_j / Δh_j) (x_j − x_{j−1})²``, ``N_j = g Σ_{i≥j} m_i`` (``x_0 = 0``)."""
    n = mass.size
    out = np.zeros((n, n))
    dh = np.diff(np.concatenate([[0.0], heights]))
    for j in range(n):
        k = -G * float(mass[j:].sum()) / dh[j]
        out[j, j] += k
        if j > 0:
            out[j - 1, j - 1] += k
            out[j - 1, j] -= k
            out[j, j - 1] -= k
    return out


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
                   contact_ratio: float = CONTACT_RATIO, contact_damping: float = CONTACT_DAMPING,
                   gravity: str = "linearized", damping: str = "links") -> dict:
    """The numbers of the exported model (what :func:`model_script` writes as ``MODEL``).

    Parameters
    ----------
    system : a :class:`~rockflex.rocking.Foundation` (any building: shear, flexural,
        frame or custom ``k_s``). A podium raises :class:`~rockflex.errors.InputError`.
    contact_stiffness : stiffness of each of the two contact springs [N/m]; default from
        ``contact_ratio``.
    contact_ratio : nominal frequency of rocking on the springs over ω_1 (default
        :data:`CONTACT_RATIO`): ``k_c = (Σ m_i h_i² (R ω_1)² + L_0^r g) / (2 B²)``.
    contact_damping : ζ_c of the vertical contact mode ``√(2 k_c / m_t)``, acting only
        while a spring is in contact (default :data:`CONTACT_DAMPING`; 0 is elastic
        contact).
    gravity : "linearized" (rockflex's ``−L_0^r g θ``) or "p-delta".
    damping : "links" (rockflex's ``c_s``, exact) or "modal" (OpenSees ``modalDamping``).

    Returns
    -------
    dict of plain numbers, lists and strings (SI units), the ``MODEL`` of the script.
    """
    s = _foundation(system)
    gravity = _option("gravity", gravity, GRAVITY)
    damping = _option("damping", damping, DAMPING)
    b = s.building
    m, h, B = b.mass, b.heights, s.half_width
    w = b.modes.frequencies
    zc = _nonnegative("contact_damping", contact_damping)
    if contact_stiffness is None:
        ratio = _nonnegative("contact_ratio", contact_ratio)
        if ratio <= 0.0:
            raise InputError("contact_ratio", f"must be positive, got {contact_ratio!r}")
        kc = (float(m @ h**2) * (ratio * w[0]) ** 2 + s.L0 * G) / (2.0 * B**2)
    else:
        kc = _nonnegative("contact_stiffness", contact_stiffness)
        ratio = None
    if 2.0 * kc * B**2 <= s.L0 * G:
        raise InputError("contact_stiffness", f"{kc:.6g} N/m is too soft: the base would be unstable on its "
                         f"springs under gravity (need 2 k_c B² > L_0 g, k_c > {s.L0 * G / (2 * B**2):.6g} N/m)")
    pdelta = _p_delta(m, h) if gravity == "p-delta" else None
    dk, pk = _rotated_frame_network(b.stiffness, h, pdelta)
    if damping == "links":
        dc, pc = _rotated_frame_network(b.damping_matrix, h)
    else:
        dc, pc = np.zeros_like(dk), {}
    frame_links = [[i + 1, float(dk[i]), float(dc[i])] for i in range(b.stories) if dk[i] != 0.0 or dc[i] != 0.0]
    x_links = [[i, j, pk.get((i, j), 0.0), pc.get((i, j), 0.0)] for i, j in sorted(set(pk) | set(pc))]
    mt = s.total_mass
    return {
        "description": (f"{b.kind} building, {b.stories} stories, T_1 = {b.modes.periods[0]:.6g} s, "
                        f"zeta = {b.damping:g}, on a rocking foundation, B = {B:.6g} m, h*_1/B = {s.aspect_ratio:.6g}"),
        "g": G,
        "mass": m.tolist(),
        "heights": h.tolist(),
        "half_width": B,
        "base_mass": s.mass,
        "damping_ratio": b.damping,
        "frame_links": frame_links,
        "x_links": x_links,
        "contact_stiffness": kc,
        "contact_ratio": ratio,
        "contact_damping": zc,
        "contact_frequency": math.sqrt(2.0 * kc / mt),
        "gravity": gravity,
        "damping": damping,
        "L0": s.L0,
        "total_mass": mt,
        "resisting_moment": s.resisting_moment,
        "overturning_angle": s.overturning_angle,
        "rockflex_periods": b.modes.periods.tolist(),
        "stiffness": b.stiffness.tolist(),
    }


def model_script(system: RockingSystem, **options) -> str:
    """The text of the OpenSeesPy script of ``system`` (options as in
    :func:`opensees_model`)."""
    from ..version import __version__
    model = opensees_model(system, **options)
    literal = _literal(model)
    return (_TEMPLATE.replace("@VERSION@", __version__)
            .replace("@DESCRIPTION@", model["description"])
            .replace("@MODEL@", literal))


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
    system : a :class:`~rockflex.rocking.Foundation` (any building kind); a podium
        raises :class:`~rockflex.errors.InputError` (field ``base.kind``).
    path : where to write the script (``.py``)
    **options : ``contact_stiffness`` [N/m], ``contact_ratio``, ``contact_damping``
        (ζ_c), ``gravity`` ("linearized" | "p-delta"), ``damping`` ("links" | "modal");
        see :func:`opensees_model`.

    Returns
    -------
    The path written. ``python PATH`` prints the fixed-base periods as JSON;
    ``python PATH --record FILE [--scale S] [--dt DT]`` runs the time history and prints
    ``theta_max`` [rad], ``roof_displacement_max`` [m] and ``seconds`` as JSON.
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
              python: str | None = None, timeout: float | None = None) -> dict:
    """Run an exported script in a subprocess and return its JSON output.

    Parameters
    ----------
    script : path of the exported model
    record : record file (PEER ``.AT2``, or text: two columns time [s] / acceleration,
        or one column with ``record_dt``), or ``None`` for the fixed-base eigen analysis
    scale : factor on the record;  dt : analysis time step [s] (default the record's)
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
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    lines = [line for line in proc.stdout.splitlines() if line.startswith("{")]
    if proc.returncode != 0 or not lines:
        tail = "\n".join(proc.stderr.strip().splitlines()[-5:])
        raise RuntimeError(f"{' '.join(cmd)} failed (exit {proc.returncode}): {tail}")
    return json.loads(lines[-1])


# --------------------------------------------------------------------------------------
# The exported script. Plain Python + openseespy; MODEL is a literal of plain numbers.
# --------------------------------------------------------------------------------------

_TEMPLATE = r'''#!/usr/bin/env python3
"""OpenSeesPy model: @DESCRIPTION@.

Exported by rockflex @VERSION@ (rockflex.opensees.export_opensees); needs only openseespy.

Usage
    python model.py
        fixed-base eigen analysis; prints {"periods": [T_1, T_2, ...]} (s)
    python model.py --record FILE [--scale S] [--dt DT] [--units g|m/s2] [--record-dt DT]
                    [--duration T]
        time history (of the first T seconds); prints JSON with theta_max (peak |base rotation|, rad),
        roof_displacement_max (peak |top floor displacement relative to the base, in the
        rotated frame|, m), seconds (wall time of the transient analysis), and more.
    FILE: PEER NGA .AT2, or text with '#' comments: two columns time [s] and
    acceleration, or one column with --record-dt. Acceleration in g unless --units m/s2.
    --dt is the analysis time step (default: the record's); the record is linear between
    its samples.

Model (2D, ndm=2, ndf=3, SI units: m, s, kg, N, rad)
    BASE node at (0, 0), the centre of the rigid foundation: horizontal DOF fixed (no
    sliding); vertical DOF y_b with the mass of everything (base and floors: the
    superstructure is axially rigid and its floors are on the centre line, so they all
    move vertically with y_b); rotation theta (massless: the rotational inertia comes
    from the floors' horizontal masses and from y_b = -+B*theta while rocking).
    Floor i: node at (0, h_i) with mass m_i horizontally; only its horizontal
    displacement x_i is free (absolute, relative to the ground). The floor displacement
    relative to the base in the rotated frame is u_i = x_i + h_i*theta.
    Lateral stiffness k_s and damping c_s of the fixed-base building, exactly, split as
        (x + h theta)' A (x + h theta) = sum_i d_i (x_i + h_i theta)^2 + x' P x:
    frame_links [i, k, c]: twoNodeLink BASE -> floor i, shear (dir 2) with the shear
        point at the base (shearDist 1): measures u_i; material Elastic(k, c);
    x_links [i, j, k, c] (0 = ground): zeroLength, horizontal, between shadow nodes
        (one per floor, at (0, 0), equalDOF'd to the floor's x) and a fixed ground node:
        measure x_j - x_i; material Elastic(k, c). Some are negative; the assembled
        matrices are k_s and c_s on u.
    Contact: under each pivot (-B, 0) and (+B, 0) a vertical spring of stiffness
    contact_stiffness, no tension (twoNodeLink from a fixed ground node to BASE with the
    shear point at the pivot); with contact_damping > 0, stiffness-proportional damping
    on the last committed tangent, so it acts only while in contact.
    Gravity: the load -m_t g on BASE; "linearized": a rotational spring -L0 g under the
    base (the overturning term of the linearized rocking equations); "p-delta": the
    geometric stiffness -N_j/dh_j of each story on the drift x_j - x_(j-1), included in
    x_links.
"""
import argparse
import json
import math
import os
import re
import shutil
import tempfile
import time

import openseespy.opensees as ops

MODEL = @MODEL@

BASE, GROUND_L, GROUND_R, GROUND_C = 1, 4, 5, 6
CONTACT_L, CONTACT_R, GRAVITY_SPRING, ROOF_GAUGE = 9001, 9002, 9003, 9004


def floor(i):
    """Node tag of floor i (1..N)."""
    return 100 + i


def shadow(i):
    """Node tag of the shadow of floor i at (0, 0) (its x is the floor's); 0 = ground."""
    return GROUND_C if i == 0 else 1000 + i


def build(fixed):
    """Build the model: fixed=True clamps the base (the fixed-base building), else the
    building stands on its rocking foundation."""
    ops.wipe()
    ops.model("basic", "-ndm", 2, "-ndf", 3)
    g, B = MODEL["g"], MODEL["half_width"]
    ops.node(BASE, 0.0, 0.0)
    ops.node(GROUND_C, 0.0, 0.0)
    ops.fix(GROUND_C, 1, 1, 1)
    if fixed:
        ops.fix(BASE, 1, 1, 1)
    else:
        ops.fix(BASE, 1, 0, 0)
        ops.mass(BASE, 0.0, MODEL["total_mass"], 0.0)
    for i, (m, h) in enumerate(zip(MODEL["mass"], MODEL["heights"]), start=1):
        ops.node(floor(i), 0.0, h)
        ops.fix(floor(i), 0, 1, 1)
        ops.mass(floor(i), m, 0.0, 0.0)
        ops.node(shadow(i), 0.0, 0.0)
        ops.fix(shadow(i), 0, 1, 1)
        ops.equalDOF(floor(i), shadow(i), 1)
    tag = 10000                                                  # links: 10001, 10002, ...
    for i, k, c in MODEL["frame_links"]:
        tag += 1
        ops.uniaxialMaterial("Elastic", tag, k, c)
        ops.element("twoNodeLink", tag, BASE, floor(i), "-mat", tag, "-dir", 2, "-shearDist", 1.0)
    for i, j, k, c in MODEL["x_links"]:
        tag += 1
        ops.uniaxialMaterial("Elastic", tag, k, c)
        ops.element("zeroLength", tag, shadow(i), shadow(j), "-mat", tag, "-dir", 1)
    top = len(MODEL["mass"])
    ops.uniaxialMaterial("Elastic", ROOF_GAUGE, 0.0)            # measures u_N, adds nothing
    ops.element("twoNodeLink", ROOF_GAUGE, BASE, floor(top), "-mat", ROOF_GAUGE, "-dir", 2, "-shearDist", 1.0)
    if fixed:
        return
    # contact: a vertical spring at each pivot, as a twoNodeLink from a fixed ground node
    # at the pivot to the base centre whose shear point is the pivot (shearDist 0), so it
    # measures the pivot's vertical displacement y_b -+ B*theta. The left link's local y
    # is up (ENT: compression only); the right link's local y is down, so its material is
    # the mirror image of ENT (Elastic with no compression stiffness).
    kc = MODEL["contact_stiffness"]
    ops.uniaxialMaterial("ENT", CONTACT_L, kc)
    ops.uniaxialMaterial("Elastic", CONTACT_R, kc, 0.0, 0.0)
    for ground, elem, x in ((GROUND_L, CONTACT_L, -B), (GROUND_R, CONTACT_R, B)):
        ops.node(ground, x, 0.0)
        ops.fix(ground, 1, 1, 1)
        ops.element("twoNodeLink", elem, ground, BASE, "-mat", elem, "-dir", 2, "-shearDist", 0.0,
                    "-doRayleigh")
    if MODEL["contact_damping"] > 0.0:
        beta = 2.0 * MODEL["contact_damping"] / MODEL["contact_frequency"]
        ops.region(1, "-ele", CONTACT_L, CONTACT_R, "-rayleigh", 0.0, 0.0, 0.0, beta)
    if MODEL["gravity"] == "linearized":
        ops.uniaxialMaterial("Elastic", GRAVITY_SPRING, -MODEL["L0"] * g)
        ops.element("zeroLength", GRAVITY_SPRING, GROUND_C, BASE, "-mat", GRAVITY_SPRING, "-dir", 3)


def eigen():
    """Fixed-base periods [s], longest first."""
    build(fixed=True)
    n = len(MODEL["mass"])
    lam = ops.eigen("-fullGenLapack", n)
    return [2.0 * math.pi / math.sqrt(v) for v in lam]


_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[EeDd][-+]?\d+)?"


def _numbers(tokens):
    out = []
    for tok in tokens:
        try:
            out.append(float(tok))
        except ValueError:
            parts = re.findall(_NUM, tok)
            if not parts or "".join(parts) != tok:
                raise SystemExit(f"error: record: cannot read {tok[:20]!r} as a number")
            out.extend(float(p.replace("D", "E").replace("d", "e")) for p in parts)
    return out


def read_record(path, units="g", record_dt=None):
    """(times [s], accelerations [m/s2]) of a PEER .AT2 or text record."""
    factor = {"g": MODEL["g"], "m/s2": 1.0}[units]
    with open(path, "rb") as f:
        raw = f.read()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    lines = text.splitlines()
    head = [line.upper() for line in lines[:4]] + ["", "", "", ""]
    at2 = path.lower().endswith(".at2") or (not head[0].lstrip().startswith("#")
                                            and ("UNITS OF" in head[2] or "NPTS" in head[3]))
    if at2:
        line = head[3]
        npts, dt = re.search(r"NPTS\s*=\s*(" + _NUM + ")", line), re.search(r"DT\s*=\s*(" + _NUM + ")", line)
        if npts and dt:
            npts, dt = npts.group(1), dt.group(1)
        else:
            npts, dt = re.findall(r"(?<![\w.])" + _NUM, line)[:2]
        npts, dt = int(float(npts.replace("D", "E"))), float(dt.replace("D", "E"))
        values = _numbers([t for line in lines[4:] for t in re.split(r"[,\s]+", line.strip()) if t])
        if len(values) != npts:
            raise SystemExit(f"error: record: AT2 header says NPTS = {npts} but {len(values)} values were read")
        return [i * dt for i in range(npts)], [v * factor for v in values]
    rows = []
    for line in lines:
        tokens = [t for t in re.split(r"[,\s]+", line.split("#", 1)[0].strip()) if t]
        if tokens:
            rows.append([float(t) for t in tokens])
    if not rows:
        raise SystemExit("error: record: no data found")
    if len(rows[0]) == 1:
        if record_dt is None:
            raise SystemExit("error: record-dt: a one-column record needs --record-dt")
        return [i * record_dt for i in range(len(rows))], [r[0] * factor for r in rows]
    return [r[0] for r in rows], [r[1] * factor for r in rows]


def _read_envelope(path):
    """absmax row of an Envelope recorder file (one value per column)."""
    with open(path) as f:
        rows = [[float(v) for v in line.split()] for line in f if line.strip()]
    return rows


def _analysis(tol):
    ops.constraints("Transformation")
    ops.numberer("RCM")
    ops.system("BandGeneral")
    ops.test("NormUnbalance", tol, 50)
    ops.algorithm("Newton")


def _rescue(target, h, tol):
    """Reach time ``target`` after a failed step: substeps and other algorithms."""
    ok = -1
    for algorithm, sub, iterations, factor in ((("Newton",), 10, 200, 1.0), (("KrylovNewton",), 10, 200, 1.0),
                                               (("ModifiedNewton", "-initial"), 100, 1000, 1.0),
                                               (("Newton",), 100, 1000, 1e3)):
        ops.algorithm(*algorithm)
        ops.test("NormUnbalance", tol * factor, iterations)
        remaining = target - ops.getTime()
        n = max(1, math.ceil(remaining / (h / sub) - 1e-6))
        ok = ops.analyze(n, remaining / n)
        if ok == 0:
            break
    ops.algorithm("Newton")
    ops.test("NormUnbalance", tol, 50)
    return ok == 0


def time_history(times, accel, dt=None, scale=1.0, duration=None):
    """Run the record (its first ``duration`` seconds if given); return the JSON
    dictionary of peaks."""
    g = MODEL["g"]
    build(fixed=False)
    tol = 1e-9 * MODEL["total_mass"] * g
    # gravity, statically
    ops.timeSeries("Linear", 1)
    ops.pattern("Plain", 1, 1)
    ops.load(BASE, 0.0, -MODEL["total_mass"] * g, 0.0)
    _analysis(tol)
    ops.integrator("LoadControl", 1.0)
    ops.analysis("Static")
    if ops.analyze(1) != 0:
        raise SystemExit("error: the gravity analysis failed")
    ops.loadConst("-time", 0.0)
    ops.wipeAnalysis()
    if MODEL["damping"] == "modal":
        _analysis(tol)
        ops.integrator("Newmark", 0.5, 0.25)
        ops.analysis("Transient")
        ops.eigen("-fullGenLapack", len(MODEL["mass"]))
        ops.modalDamping(MODEL["damping_ratio"])
        ops.wipeAnalysis()
    # the record
    t0 = times[0]
    times = [t - t0 for t in times]
    duration = times[-1] if duration is None else min(duration, times[-1])
    steps = [b - a for a, b in zip(times, times[1:])]
    uniform = max(steps) - min(steps) <= 1e-9 * max(steps)
    if uniform:
        ops.timeSeries("Path", 2, "-dt", times[-1] / (len(times) - 1), "-values", *accel, "-factor", scale)
    else:
        ops.timeSeries("Path", 2, "-time", *times, "-values", *accel, "-factor", scale)
    ops.pattern("UniformExcitation", 2, 1, "-accel", 2)
    h = sorted(steps)[len(steps) // 2] if dt is None else dt
    nsteps = max(1, math.ceil(duration / h - 1e-9))
    h = duration / nsteps
    folder = tempfile.mkdtemp(prefix="rockflex-opensees-")
    files = {k: os.path.join(folder, k + ".out") for k in ("theta", "roof", "contact")}
    ops.recorder("EnvelopeNode", "-file", files["theta"], "-node", BASE, "-dof", 3, "disp")
    ops.recorder("EnvelopeElement", "-file", files["roof"], "-ele", ROOF_GAUGE, "basicDeformation")
    ops.recorder("EnvelopeElement", "-file", files["contact"], "-ele", CONTACT_L, CONTACT_R, "basicDeformation")
    _analysis(tol)
    ops.integrator("Newmark", 0.5, 0.25)
    ops.analysis("Transient")
    theta_ov = MODEL["overturning_angle"]
    chunk = max(1, int(round(1.0 / h)))                          # check overturning every ~1 s
    done, overturned, rescued, failed = 0, False, 0, False
    start = time.perf_counter()
    while done < nsteps:
        n = min(chunk, nsteps - done)
        if ops.analyze(n, h) == 0:
            done += n
        else:                                                    # retry the failed step
            done = int(round(ops.getTime() / h))
            if not _rescue((done + 1) * h, h, tol):
                failed = True
                break
            rescued += 1
            done += 1
        if abs(ops.nodeDisp(BASE, 3)) >= theta_ov:
            overturned = True
            break
    seconds = time.perf_counter() - start
    ops.wipe()                                                   # flushes the envelopes
    theta = _read_envelope(files["theta"])
    roof = _read_envelope(files["roof"])
    contact = _read_envelope(files["contact"])
    shutil.rmtree(folder, ignore_errors=True)
    # contact deformations: left < 0 and right > 0 in contact (see build)
    return {
        "theta_max": theta[2][0],
        "roof_displacement_max": roof[2][0],
        "seconds": seconds,
        "overturned": overturned,
        "uplifted": contact[1][0] >= 0.0 or contact[0][1] <= 0.0,
        "failed": failed,
        "rescued_steps": rescued,
        "dt": h,
        "steps": done,
        "time": done * h,
        "scale": scale,
        "gravity": MODEL["gravity"],
        "damping": MODEL["damping"],
        "contact_stiffness": MODEL["contact_stiffness"],
        "contact_damping": MODEL["contact_damping"],
    }


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--record", help="record file (.AT2, or text: time/accel or one column)")
    p.add_argument("--scale", type=float, default=1.0, help="factor on the record")
    p.add_argument("--dt", type=float, default=None, help="analysis time step [s] (default: the record's)")
    p.add_argument("--units", choices=("g", "m/s2"), default="g", help="units of the record (default g)")
    p.add_argument("--record-dt", type=float, default=None, help="time step of a one-column record [s]")
    p.add_argument("--duration", type=float, default=None, help="analyse only the first DURATION seconds")
    args = p.parse_args(argv)
    if args.record is None:
        print(json.dumps({"periods": eigen()}))
        return
    for name in ("dt", "duration", "record_dt"):
        value = getattr(args, name)
        if value is not None and not value > 0.0:
            raise SystemExit(f"error: {name.replace('_', '-')}: must be positive")
    times, accel = read_record(args.record, args.units, args.record_dt)
    print(json.dumps(time_history(times, accel, args.dt, args.scale, args.duration)))


if __name__ == "__main__":
    main()
'''
