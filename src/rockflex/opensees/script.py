#!/usr/bin/env python3
"""OpenSeesPy model of a building on a rocking foundation or podium, exported by rockflex.

Needs only openseespy. The system (its description, the rockflex version that wrote it,
every number) is the block MODEL below the imports: rockflex.opensees.export_opensees
writes that block and nothing else, so the code is the same for every system. The copy
inside the rockflex package (rockflex/opensees/script.py) holds an example system
(3 stories, T_1 = 0.3 s, on a foundation) and runs as it is.

Usage
    python model.py
        fixed-base eigen analysis; prints {"periods": [T_1, T_2, ...]} (s)
    python model.py --record FILE [--scale S] [--dt DT] [--converge TOL] [--units g|m/s2]
                    [--record-dt DT] [--duration T]
        time history (of the first T seconds); prints JSON with theta_max (peak |base or
        column rotation|, rad), roof_displacement_max (peak |top floor displacement
        relative to the base or cap, in the rotated frame|, m), dt (the step used, also
        on stderr), seconds (wall time of the transient analysis), and more.
    FILE: PEER NGA .AT2, or text with '#' comments: two columns time [s] and
    acceleration, or one column with --record-dt. Acceleration in g unless --units m/s2.
    The record is linear between its samples. --dt is the analysis time step; by default
    the record's, or less where the contact springs need it (auto_step). --converge TOL
    halves the step until theta_max and the roof displacement change by less than TOL.

Model (2D, ndm=2, ndf=3, SI units: m, s, kg, N, rad; linearized kinematics)
    BASE node at (0, 0): the centre of the rigid foundation, or the bottom centre of the
    podium's columns (all N_c of them as one: they rock alike under a rigid cap).
    Horizontal DOF fixed (no sliding); vertical DOF y_b; rotation theta.
    Floor i: node at (0, h_i) (podium: (0, 2H + h_i)), mass m_i horizontally; only its
    horizontal displacement x_i is free (absolute, relative to the ground). The
    superstructure is axially rigid with its floors on the centre line, so its vertical
    mass moves with the base (foundation) or the cap (podium). The floor displacement
    relative to the base in the rotated frame is u_i = x_i + l_i*theta, l_i = h_i
    (foundation) or 2H (podium: the cap translates by -2H*theta).
    Lateral stiffness k_s and damping c_s of the fixed-base building, exactly, split as
        (x + l theta)' A (x + l theta) = sum_i d_i (x_i + l_i theta)^2 + x' P x:
    frame_links [i, k, c]: twoNodeLink BASE -> floor i (podium: -> its shadow at
        (0, 2H)), shear (dir 2) with the shear point at the far end (shearDist 1):
        measures u_i; material Elastic(k, c);
    x_links [i, j, k, c] (0 = ground): zeroLength, horizontal, between shadow nodes
        (one per floor, at the building's base, equalDOF'd to the floor's x) and a fixed
        ground node: measure x_j - x_i; material Elastic(k, c). Some are negative; the
        assembled matrices are k_s and c_s on u.
    Foundation: y_b carries the mass of everything, m_t; theta has no mass of its own.
    Podium: BASE carries the columns' mass vertically and, as rotational mass, the
        columns' rotary inertia and horizontal mass (their centre moves by -H*theta) and
        the cap's horizontal mass (-2H*theta); a moment pattern gives these masses their
        share of the ground acceleration. CAP (y only) carries the cap's and the
        building's vertical mass.
    Contact: under each pivot (-B, 0) and (+B, 0) a vertical spring of stiffness
    contact_stiffness, no tension (twoNodeLink from a fixed ground node to BASE with the
    shear point at the pivot). Podium: also between the column tops' corners and the
    cap (twoNodeLinks from the cap's corner nodes, equalDOF'd to CAP, to BASE: in the
    linearized kinematics a top corner moves vertically as the bottom corner below it).
    With contact_damping > 0, stiffness-proportional damping on the last committed
    tangent of these springs, so it acts only while in contact.
    Gravity: the loads of the masses, statically; "linearized": a rotational spring
    -rocking_stiffness under BASE (-L0 g, or -M_theta g H for the podium: the overturning
    term of the linearized rocking equations); "p-delta": the geometric stiffness
    -N_j/dh_j of each story on its drift, included in the links (foundation: instead of
    the rotational spring; podium: on the drifts relative to the cap, besides it).
"""
import argparse
import json
import math
import os
import re
import shutil
import sys
import tempfile
import time

import openseespy.opensees as ops

# --- MODEL: begin (export_opensees replaces the lines down to the end marker) ---
# Written by rockflex (an example; an exported script names the version that wrote it).
MODEL = {
    "description": ("shear building, 3 stories, T_1 = 0.3 s, zeta = 0.05, on a rocking foundation, "
                    "B = 1.68523 m, h*_1/B = 4"),
    "base": "foundation",
    "g": 9.81,
    "mass": [100000.0, 100000.0, 100000.0],
    "heights": [3.0, 6.0, 9.0],
    "damping_ratio": 0.05,
    "half_width": 1.6852347027881,
    "base_mass": 100000.0,
    "L0": 1800000.0,
    "frame_links": [
        [1, 0.0, 141848.55752604894],
        [2, 0.0, 162147.67224155564],
        [3, 73823432.28871953, 244749.85117980617],
    ],
    "x_links": [
        [0, 1, 221470296.86615857, 268105.65153025783],
        [0, 2, 0.0, 20299.114715507167],
        [0, 3, -73823432.28871953, -102901.29365375743],
        [1, 2, 221470296.86615857, 186909.1926682292],
        [1, 3, 0.0, 40598.229431014355],
        [2, 3, 221470296.86615857, 227507.42209924362],
    ],
    "contact_stiffness": 389224751046.12103,
    "contact_ratio": 20.0,
    "contact_damping": 1.0,
    "contact_frequency": 1395.0353956909498,
    "contact_rocking_frequency": 418.8790204786389,
    "gravity": "linearized",
    "damping": "links",
    "rocking_stiffness": 17658000.0,
    "total_mass": 400000.0,
    "resisting_moment": 6612860.973740505,
    "overturning_angle": 0.3744966006195778,
    "rockflex_periods": [0.30000000000000016, 0.10706876036766287, 0.07409388111524015],
    "stiffness": [
        [442940593.73231715, -221470296.86615857, 0.0],
        [-221470296.86615857, 442940593.73231715, -221470296.86615857],
        [0.0, -221470296.86615857, 221470296.86615857],
    ],
}
# --- MODEL: end ---

BASE, GROUND_L, GROUND_R, GROUND_C = 1, 4, 5, 6
CAP, CAP_L, CAP_R, GROUND_TOP = 7, 8, 9, 10                               # podium only
CONTACT_L, CONTACT_R, GRAVITY_SPRING, ROOF_GAUGE = 9001, 9002, 9003, 9004
CAP_CONTACT_L, CAP_CONTACT_R = 9005, 9006                                 # podium only


def podium():
    """True for a building on a rocking podium, False for a rocking foundation."""
    return MODEL["base"] == "podium"


def floor(i):
    """Node tag of floor i (1..N)."""
    return 100 + i


def shadow(i):
    """Node tag of the shadow of floor i at the building's base (its x is the floor's);
    0 = the ground there."""
    if i == 0:
        return GROUND_TOP if podium() else GROUND_C
    return 1000 + i


def contact(elem, corner, body, k, compression):
    """A vertical no-tension spring of stiffness k between the node ``corner`` of the
    lower body (or the cap) at (-+B, y) and the node ``body`` at (0, y): a twoNodeLink
    whose shear point is the corner (shearDist 0), so that it measures the vertical
    displacement at the corner of ``body`` minus that of ``corner`` in its local y,
    which is up for a link from the left corner and down for one from the right.
    ``compression`` is the sign of that deformation in contact: -1 takes ENT, +1 its
    mirror image (Elastic with no stiffness for negative deformations)."""
    if compression < 0:
        ops.uniaxialMaterial("ENT", elem, k)
    else:
        ops.uniaxialMaterial("Elastic", elem, k, 0.0, 0.0)
    ops.element("twoNodeLink", elem, corner, body, "-mat", elem, "-dir", 2, "-shearDist", 0.0, "-doRayleigh")


def build(fixed):
    """Build the model: fixed=True clamps the base (the fixed-base building), else the
    building stands on its rocking foundation or podium."""
    ops.wipe()
    ops.model("basic", "-ndm", 2, "-ndf", 3)
    level = 2.0 * MODEL["column_half_height"] if podium() else 0.0    # where the building stands
    ops.node(BASE, 0.0, 0.0)
    ops.node(GROUND_C, 0.0, 0.0)
    ops.fix(GROUND_C, 1, 1, 1)
    if podium():
        ops.node(GROUND_TOP, 0.0, level)
        ops.fix(GROUND_TOP, 1, 1, 1)
    if fixed:
        ops.fix(BASE, 1, 1, 1)
    else:
        ops.fix(BASE, 1, 0, 0)                                   # no sliding
        if podium():
            # the columns' mass (at their centre, x = -H theta) and the cap's horizontal
            # mass (x = -2H theta) as the rotational mass of BASE; the ground acceleration
            # they feel is the moment of the pattern in time_history
            H, B = MODEL["column_half_height"], MODEL["half_width"]
            mc = MODEL["columns"] * MODEL["column_mass"]
            ops.mass(BASE, 0.0, mc, mc * (H**2 + (B**2 + H**2) / 3.0) + 4.0 * H**2 * MODEL["cap_mass"])
        else:
            ops.mass(BASE, 0.0, MODEL["total_mass"], 0.0)
    for i, (m, h) in enumerate(zip(MODEL["mass"], MODEL["heights"]), start=1):
        ops.node(floor(i), 0.0, level + h)
        ops.fix(floor(i), 0, 1, 1)
        ops.mass(floor(i), m, 0.0, 0.0)
        ops.node(shadow(i), 0.0, level)
        ops.fix(shadow(i), 0, 1, 1)
        ops.equalDOF(floor(i), shadow(i), 1)
    # frame links (foundation: to the floor at h_i; podium: to its shadow on the cap at 2H)
    lever = shadow if podium() else floor
    tag = 10000                                                  # links: 10001, 10002, ...
    for i, k, c in MODEL["frame_links"]:
        tag += 1
        ops.uniaxialMaterial("Elastic", tag, k, c)
        ops.element("twoNodeLink", tag, BASE, lever(i), "-mat", tag, "-dir", 2, "-shearDist", 1.0)
    for i, j, k, c in MODEL["x_links"]:
        tag += 1
        ops.uniaxialMaterial("Elastic", tag, k, c)
        ops.element("zeroLength", tag, shadow(i), shadow(j), "-mat", tag, "-dir", 1)
    top = len(MODEL["mass"])
    ops.uniaxialMaterial("Elastic", ROOF_GAUGE, 0.0)            # measures u_N, adds nothing
    ops.element("twoNodeLink", ROOF_GAUGE, BASE, lever(top), "-mat", ROOF_GAUGE, "-dir", 2, "-shearDist", 1.0)
    if fixed:
        return
    B, kc = MODEL["half_width"], MODEL["contact_stiffness"]
    ops.node(GROUND_L, -B, 0.0)
    ops.node(GROUND_R, B, 0.0)
    ops.fix(GROUND_L, 1, 1, 1)
    ops.fix(GROUND_R, 1, 1, 1)
    # contact with the ground: a vertical spring under each pivot (-B, 0) and (+B, 0) of
    # the base (foundation) or of the columns (podium), measuring y_b -+ B*theta; the
    # base lifts off the left spring with a positive deformation, off the right one with
    # a negative one
    contact(CONTACT_L, GROUND_L, BASE, kc, -1)
    contact(CONTACT_R, GROUND_R, BASE, kc, +1)
    contacts = [CONTACT_L, CONTACT_R]
    if podium():
        # the cap: it translates only; its vertical DOF carries the cap and the building
        ops.node(CAP, 0.0, level)
        ops.fix(CAP, 1, 0, 1)
        ops.mass(CAP, 0.0, MODEL["cap_mass"] + sum(MODEL["mass"]), 0.0)
        # the cap on the column tops, at their corners (-+B, 2H), whose vertical
        # displacement is the bottom corners' (y_b -+ B*theta, linearized): springs from
        # the cap's corner nodes, placed at (-+B, 0), to BASE; the column pushes up into
        # the cap in contact, so here the left one is the mirror image of ENT
        for node, x in ((CAP_L, -B), (CAP_R, B)):
            ops.node(node, x, 0.0)
            ops.fix(node, 1, 0, 1)
            ops.equalDOF(CAP, node, 2)
        contact(CAP_CONTACT_L, CAP_L, BASE, kc, +1)
        contact(CAP_CONTACT_R, CAP_R, BASE, kc, -1)
        contacts += [CAP_CONTACT_L, CAP_CONTACT_R]
    if MODEL["contact_damping"] > 0.0:
        beta = 2.0 * MODEL["contact_damping"] / MODEL["contact_frequency"]
        ops.region(1, "-ele", *contacts, "-rayleigh", 0.0, 0.0, 0.0, beta)
    if MODEL["gravity"] == "linearized" or podium():
        ops.uniaxialMaterial("Elastic", GRAVITY_SPRING, -MODEL["rocking_stiffness"])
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
                raise SystemExit(f"error: record: cannot read {tok[:20]!r} as a number") from None
            out.extend(float(p.replace("D", "E").replace("d", "e")) for p in parts)
    return out


def read_record(path, units="g", record_dt=None):
    """(times [s], accelerations [m/s2]) of a PEER .AT2 or text record."""
    factor = {"g": MODEL["g"], "m/s2": 1.0}[units]
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as exc:
        raise SystemExit(f"error: record: cannot read {path}: {exc.strerror or exc}") from None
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
            raise SystemExit(f"error: record: AT2 header says NPTS = {npts} "
                             f"but {len(values)} values were read")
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


STEPS_PER_ROCKING_PERIOD = 20
"""The automatic step resolves the period of rocking on the contact springs,
2 pi / contact_rocking_frequency, with at least this many steps ..."""
STEPS_PER_VERTICAL_PERIOD = {"foundation": 4, "podium": 16}
"""... and the period of the vertical contact mode, 2 pi / contact_frequency, with at
least this many (docs/opensees.md, "The time step": the measurements that chose them)."""
INTEGRATOR = {"foundation": ("Newmark", 0.5, 0.25), "podium": ("HHT", 0.9)}
"""The transient integrator: Newmark's average acceleration rule; for the podium HHT
(alpha = 0.9), whose slight numerical damping of the fastest modes (the columns
rattling between ground and cap on their springs) lets the step converge at
STEPS_PER_VERTICAL_PERIOD instead of well below it."""
CONVERGE_HALVINGS = 6
"""--converge halves the step at most this many times."""


def record_step(times):
    """Median sample interval of the record [s]."""
    steps = sorted(b - a for a, b in zip(times, times[1:]))
    return steps[len(steps) // 2]


def auto_step(times):
    """The analysis step used when --dt is not given [s]: the record's own step, or less
    where the contact springs need it (STEPS_PER_ROCKING_PERIOD,
    STEPS_PER_VERTICAL_PERIOD)."""
    return min(record_step(times),
               2.0 * math.pi / MODEL["contact_rocking_frequency"] / STEPS_PER_ROCKING_PERIOD,
               2.0 * math.pi / MODEL["contact_frequency"] / STEPS_PER_VERTICAL_PERIOD[MODEL["base"]])


def gravity_loads():
    """Static gravity loads: the weight of everything on the base (foundation); the cap's
    and the building's on the cap, the columns' on the columns (podium)."""
    g = MODEL["g"]
    if podium():
        ops.load(CAP, 0.0, -(MODEL["cap_mass"] + sum(MODEL["mass"])) * g, 0.0)
        ops.load(BASE, 0.0, -MODEL["columns"] * MODEL["column_mass"] * g, 0.0)
    else:
        ops.load(BASE, 0.0, -MODEL["total_mass"] * g, 0.0)


def time_history(times, accel, dt=None, scale=1.0, duration=None):
    """Run the record (its first ``duration`` seconds if given) at the analysis step
    ``dt`` (default :func:`auto_step`); return the JSON dictionary of peaks."""
    g = MODEL["g"]
    build(fixed=False)
    tol = 1e-9 * MODEL["total_mass"] * g
    # gravity, statically
    ops.timeSeries("Linear", 1)
    ops.pattern("Plain", 1, 1)
    gravity_loads()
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
    if podium():
        # the inertia of the masses on BASE's rotation under the ground acceleration:
        # the columns' (x = -H theta) and the cap's (x = -2H theta)
        H = MODEL["column_half_height"]
        ops.pattern("Plain", 3, 2)
        ops.load(BASE, 0.0, 0.0, H * MODEL["columns"] * MODEL["column_mass"] + 2.0 * H * MODEL["cap_mass"])
    h = auto_step(times) if dt is None else dt
    nsteps = max(1, math.ceil(duration / h - 1e-9))
    h = duration / nsteps
    folder = tempfile.mkdtemp(prefix="rockflex-opensees-")
    files = {k: os.path.join(folder, k + ".out") for k in ("theta", "roof", "contact")}
    ops.recorder("EnvelopeNode", "-file", files["theta"], "-node", BASE, "-dof", 3, "disp")
    ops.recorder("EnvelopeElement", "-file", files["roof"], "-ele", ROOF_GAUGE, "basicDeformation")
    ops.recorder("EnvelopeElement", "-file", files["contact"], "-ele", CONTACT_L, CONTACT_R,
                 "basicDeformation")
    _analysis(tol)
    ops.integrator(*INTEGRATOR[MODEL["base"]])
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
    # ground contact deformations: left < 0 and right > 0 in contact (see build)
    return {
        "theta_max": theta[2][0],
        "roof_displacement_max": roof[2][0],
        "seconds": seconds,
        "overturned": overturned,
        "uplifted": contact[1][0] >= 0.0 or contact[0][1] <= 0.0,
        "failed": failed,
        "rescued_steps": rescued,
        "dt": h,
        "dt_source": "auto" if dt is None else "given",
        "steps": done,
        "time": done * h,
        "scale": scale,
        "base": MODEL["base"],
        "gravity": MODEL["gravity"],
        "damping": MODEL["damping"],
        "contact_stiffness": MODEL["contact_stiffness"],
        "contact_damping": MODEL["contact_damping"],
    }


def converged_history(times, accel, dt=None, scale=1.0, duration=None, tol=0.01):
    """Halve the step (from ``dt``, default :func:`auto_step`) until theta_max and the
    roof displacement both change by less than ``tol`` (relative) between two runs, at
    most CONVERGE_HALVINGS times; return the finer run's dictionary, with
    ``converged``, the coarser run's step ``dt_converged`` and every run's (dt,
    theta_max, roof_displacement_max) in ``dt_history``."""
    h = auto_step(times) if dt is None else dt
    runs = [time_history(times, accel, h, scale, duration)]
    ok = False
    for _ in range(CONVERGE_HALVINGS):
        h = 0.5 * runs[-1]["dt"]
        runs.append(time_history(times, accel, h, scale, duration))
        a, b = runs[-2], runs[-1]
        if a["failed"] or b["failed"] or a["overturned"] or b["overturned"]:
            break
        ok = all(abs(b[k] - a[k]) <= tol * abs(b[k]) for k in ("theta_max", "roof_displacement_max"))
        if ok:
            break
    out = dict(runs[-1])
    out["dt_source"] = "converged" if ok else "not converged"
    out["converged"] = ok
    out["dt_converged"] = runs[-2]["dt"]
    out["dt_history"] = [[r["dt"], r["theta_max"], r["roof_displacement_max"]] for r in runs]
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=f"OpenSeesPy model: {MODEL['description']}.",
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--record", help="record file (.AT2, or text: time/accel or one column)")
    p.add_argument("--scale", type=float, default=1.0, help="factor on the record")
    p.add_argument("--dt", type=float, default=None,
                   help="analysis time step [s] (default: the record's, or less where the contact "
                        "springs need it)")
    p.add_argument("--converge", type=float, default=None, metavar="TOL",
                   help="halve the step from --dt (or the default) until theta_max and the roof "
                        "displacement change by less than TOL (e.g. 0.01)")
    p.add_argument("--units", choices=("g", "m/s2"), default="g", help="units of the record (default g)")
    p.add_argument("--record-dt", type=float, default=None, help="time step of a one-column record [s]")
    p.add_argument("--duration", type=float, default=None, help="analyse only the first DURATION seconds")
    args = p.parse_args(argv)
    if args.record is None:
        print(json.dumps({"periods": eigen()}))
        return
    for name in ("dt", "duration", "record_dt", "converge"):
        value = getattr(args, name)
        if value is not None and not value > 0.0:
            raise SystemExit(f"error: {name.replace('_', '-')}: must be positive")
    times, accel = read_record(args.record, args.units, args.record_dt)
    if len(times) < 2:
        raise SystemExit("error: record: needs at least two samples")
    if args.converge is None:
        out = time_history(times, accel, args.dt, args.scale, args.duration)
    else:
        out = converged_history(times, accel, args.dt, args.scale, args.duration, args.converge)
    print(f"dt = {out['dt']:.6g} s ({out['dt_source']}), {out['steps']} steps", file=sys.stderr)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
