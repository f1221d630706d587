"""The P-Δ (gravity) option, ``gravity="p-delta"`` (rockflex/model/gravity.py,
docs/physics.md "Gravity (P-Δ)"), against checks that do not share its code:

* the closed form of a SDOF on a fixed base, ``ω²_pΔ = ω² − g/h`` (the inverted pendulum
  on a spring; e.g. Chopra, *Dynamics of Structures*, the "P-Δ effect" of a cantilever
  with a lumped mass), and the story geometric stiffness from its own definition (the
  drop of every floor under the story drifts);
* the rocking phase of a SDOF on a foundation: its unstable eigenvalue from the 2×2
  determinant written out by hand, its rigid limit ``−m g h / I`` (the linearized
  block) and the "falling pencil" (with the P-Δ terms a slender rigid body falling over
  loads its floors by nothing, so the floors' lean nearly vanishes in the rocking mode);
* the engine against ``tests/reference.py`` (solve_ivp, DOP853, on the physical
  coordinates with the gravity terms, ``gravity="p-delta"``), both bases;
* the energy balance with the gravity potential, and that potential against the
  second-order expansion of ``g Σ m_i y_i`` written independently;
* the OpenSees export with ``--gravity p-delta`` (story P-Δ on the absolute drifts):
  fixed-base periods equal, and a near-field time history that agrees with rockflex's
  P-Δ model, not with the model without it;
* the default stays the paper's model, bit for bit.
"""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import scipy.linalg

import rockflex as rf
from reference import reference_response
from rockflex.constants import G
from rockflex.errors import InputError
from rockflex.io.systems import preset, system_from_dict, system_to_dict
from rockflex.model.gravity import elastic_building, geometric_stiffness, with_gravity
from rockflex.model.hybrid import ROCK, HybridSystem
from rockflex.model.uplifted import uplifted_modes


def _foundation(building, aspect=5.0, base_mass=None):
    mb = building.mass.mean() if base_mass is None else base_mass
    return rf.Foundation(building, building.modes.effective_height[0] / aspect, mb)


def _podium(building):
    cap = building.total_mass / building.stories
    return rf.Podium(building, 4, 1.5, 0.3, cap / 40.0, cap)


def _sdof(m=1.0e5, h=6.0, omega=8.0, damping=0.0):
    return rf.Building([m], [[m * omega**2]], [h], damping)


def _record(name, seconds, scale=1.0):
    rec = rf.get_record(name)
    n = int(round(seconds / rec.dt)) + 1
    return rf.Record(rec.time[:n], rec.acceleration[:n] * scale, name=name)


# -- the fixed-base phase ---------------------------------------------------------------

def test_sdof_fixed_base_frequency_is_the_closed_form():
    m, h, w = 2.0e5, 5.0, 7.0
    s = rf.Foundation(_sdof(m, h, w), 1.0, 0.0, gravity="p-delta")
    assert s.building.modes.frequencies[0] ** 2 == pytest.approx(w**2 - G / h, rel=1e-13)
    assert elastic_building(s.building).modes.frequencies[0] == pytest.approx(w, rel=1e-14)


def test_geometric_stiffness_is_the_drop_of_the_floors():
    """½ uᵀ k_G u = g Σ m_i δ_i, δ_i = Σ_{j≤i} (u_j − u_{j−1})²/(2Δh_j), floor by floor."""
    rng = np.random.default_rng(3)
    m = rng.uniform(0.5e5, 2e5, 6)
    h = np.cumsum(rng.uniform(2.5, 4.5, 6))
    kG = geometric_stiffness(m, h)
    for _ in range(5):
        u = rng.normal(size=6) * 0.05
        drift = np.diff(np.concatenate([[0.0], u]))
        dh = np.diff(np.concatenate([[0.0], h]))
        drop = np.cumsum(drift**2 / (2.0 * dh))
        assert 0.5 * u @ kG @ u == pytest.approx(G * m @ drop, rel=1e-12)


def test_buckling_under_gravity_is_a_named_error():
    with pytest.raises(InputError, match="gravity"):
        rf.Foundation(_sdof(1e5, 10.0, 0.9), 1.0, 0.0, gravity="p-delta")      # ω² < g/h
    with pytest.raises(InputError, match="gravity"):
        rf.Foundation(_sdof(), 1.0, 0.0, gravity="P-Delta")


# -- the rocking phase ------------------------------------------------------------------

def _sdof_rocking_roots(m, h, B, k):
    """Both roots λ of det(K − λM) = 0 for a SDOF (mass m at h, no base mass) rocking on
    a foundation with the P-Δ terms, written out:
    M = [[I, m h], [m h, m]], K = [[−m g h, −m g], [−m g, k − m g/h]], I = m (h² + B²):
    λ² (I m − m² h²) − λ (I k' + m² g h) − m g (h k' + m g) = 0, k' = k − m g/h."""
    I = m * (h**2 + B**2)
    kp = k - m * G / h
    a, b, c = I * m - m**2 * h**2, -(I * kp + m**2 * G * h), -m * G * (h * kp + m * G)
    disc = np.sqrt(b * b - 4 * a * c)
    return sorted([(-b - disc) / (2 * a), (-b + disc) / (2 * a)])


def test_sdof_rocking_eigenvalues_are_the_closed_form():
    m, h, w, B = 1.0e5, 8.0, 6.0, 1.6
    s = rf.Foundation(_sdof(m, h, w), B, 0.0, gravity="p-delta")
    lam0, lam1 = _sdof_rocking_roots(m, h, B, m * w**2)
    up = uplifted_modes(s)
    assert up.rocking_eigenvalue == pytest.approx(lam0, rel=1e-12)
    assert up.eigen_rocking_eigenvalue == pytest.approx(lam0, rel=1e-12)
    assert up.frequencies[0] ** 2 == pytest.approx(lam1, rel=1e-12)
    # the engine's rocking-phase state matrix: its growing eigenvalue is √(−λ₀)
    ev = np.linalg.eigvals(HybridSystem(s, 1).A[ROCK])
    assert ev.real.max() == pytest.approx(np.sqrt(-lam0), rel=1e-12)
    # and the option matters at this size: the paper's model is 3 % off here
    assert abs(uplifted_modes(with_gravity(s, "none")).rocking_eigenvalue / lam0 - 1) > 0.02


def test_rigid_limit_and_the_falling_pencil():
    """A stiff SDOF rocks as the linearized rigid block, λ₀ → −m g h / I, with or without
    P-Δ; with it the floor barely leans in the rocking mode (D ≈ (λ a + g)θ/ω²: a body
    falling over loads its floors by nothing), without it the lean is the inertial λ a/ω²."""
    m, h, B = 1.0e5, 8.0, 1.0
    rigid = -m * G * h / (m * (h**2 + B**2))
    stiff = rf.Foundation(_sdof(m, h, 300.0), B, 0.0, gravity="p-delta")
    assert uplifted_modes(stiff).rocking_eigenvalue == pytest.approx(rigid, rel=1e-4)
    soft = rf.Foundation(_sdof(m, h, 6.0), B, 0.0, gravity="p-delta")
    shapes = {g: uplifted_modes(with_gravity(soft, g)).shapes for g in ("none", "p-delta")}
    lean = {g: abs(x[1, 0] / x[0, 0]) for g, x in shapes.items()}      # u/θ in the rocking mode
    assert lean["p-delta"] < 0.05 * lean["none"]


def test_secular_equation_agrees_with_the_eigenproblem_under_gravity():
    for b in (rf.uniform_building("shear", 10, 1.0), rf.uniform_building("flexural", 12, 1.5)):
        up = uplifted_modes(with_gravity(_foundation(b, 5.0), "p-delta"))
        assert up.max_relative_difference < 1e-10
        w = up.fixed_frequencies
        assert np.all(up.frequencies > w) and np.all(up.frequencies[:-1] < w[1:])      # interlacing


def test_overturning_angle_is_the_static_equilibrium():
    b = rf.uniform_building("shear", 10, 1.0)
    s = with_gravity(_foundation(b), "p-delta")
    M, C, K, e = s.physical_matrices()
    z = np.linalg.solve(K, -np.concatenate([[s.resisting_moment], np.zeros(b.stories)]))
    assert s.overturning_angle == pytest.approx(z[0], rel=1e-10)
    assert s.overturning_angle < with_gravity(s, "none").overturning_angle
    # the surrogate's θ_ov is its own (one mode kept) and lies between
    hs = HybridSystem(s, 1)
    assert s.overturning_angle < hs.overturning_angle < with_gravity(s, "none").overturning_angle


# -- time histories ---------------------------------------------------------------------

def _base_dict(s):
    if s.kind == "foundation":
        return {"kind": "foundation", "half_width": s.half_width, "mass": s.mass}
    return {"kind": "podium", "columns": s.columns, "column_half_height": s.column_half_height,
            "column_half_width": s.column_half_width, "column_mass": s.column_mass, "cap_mass": s.cap_mass}


def _reference_damping(b):
    """c_s = m Φ diag(2ζω) Φᵀ m on the modes of k_s − k_G (rockflex's modal damping under
    gravity), from scipy's eigh and the reference's own geometric stiffness."""
    dh = np.diff(np.concatenate([[0.0], b.heights]))
    D = np.eye(b.stories) - np.eye(b.stories, k=-1)
    kg = D.T @ np.diag(G * np.cumsum(b.mass[::-1])[::-1] / dh) @ D
    w2, phi = scipy.linalg.eigh(b.stiffness - kg, np.diag(b.mass))
    mphi = b.mass[:, None] * phi
    return mphi @ np.diag(2.0 * b.damping * np.sqrt(w2)) @ mphi.T


@pytest.mark.parametrize("base", ["foundation", "podium"])
@pytest.mark.parametrize("bname", ["shear10", "flexural8"])
def test_engine_matches_independent_integration_with_gravity(bname, base):
    b = {"shear10": rf.uniform_building("shear", 10, 1.0),
         "flexural8": rf.uniform_building("flexural", 8, 0.7)}[bname]
    s = with_gravity(_foundation(b) if base == "foundation" else _podium(b), "p-delta")
    rec = _record("El Centro", 10.0, 1.0 if base == "foundation" else 0.7)
    ours = rf.simulate(s, rec, model="full", series=False)
    ref = reference_response(b.mass, b.stiffness, _reference_damping(b), b.heights, _base_dict(s), rec.time,
                             rec.acceleration, rest_velocity=ours.hybrid.rest_velocity,
                             rest_amplitude=ours.hybrid.rest_amplitude, gravity="p-delta")
    assert ours.uplifts > 0 and ours.overturned == ref["overturned"]
    assert ours.theta_max == pytest.approx(ref["theta_max"], rel=1e-6)
    assert ours.roof_displacement_max == pytest.approx(ref["roof_displacement_max"], rel=1e-6)
    assert ours.base_shear_max == pytest.approx(ref["base_shear_max"], rel=1e-6)
    assert ours.hybrid.overturning_angle == pytest.approx(ref["overturning_angle"], rel=1e-10)
    if base == "foundation":
        assert (ours.uplifts, ours.impacts) == (ref["uplifts"], ref["impacts"])
    # the gravity terms move the answer far beyond that tolerance (the test can fail)
    plain = rf.simulate(s, rec, model="full", series=False, gravity="none")
    assert abs(plain.roof_displacement_max / ours.roof_displacement_max - 1) > 1e-4


@pytest.mark.parametrize("base", ["foundation", "podium"])
def test_energy_balance_with_the_gravity_potential(base):
    b = rf.uniform_building("shear", 6, 0.6)
    s = with_gravity(_foundation(b, 4.0) if base == "foundation" else _podium(b), "p-delta")
    for model in ("full", "surrogate"):
        r = rf.simulate(s, _record("Northridge", 10.0, 0.8), model=model, series=False)
        assert r.uplifts > 0 and r.energy_balance_error < 1e-9


def test_gravity_potential_is_the_expansion_of_the_weights_height():
    """½ zᵀKz + M_r|θ| against g Σ m_i (B|θ| − u_i θ − h_i θ²/2 − δ_i) + m_b g B|θ| +
    ½ uᵀ k_s u (floor i at height (h_i − δ_i) cos θ + (B ∓ u_i) sin|θ| about the pivot)."""
    b = rf.uniform_building("flexural", 5, 0.5)
    s = with_gravity(_foundation(b, 4.0), "p-delta")
    hs = HybridSystem(s, 5)
    rng = np.random.default_rng(7)
    el = elastic_building(s.building)
    dh = np.diff(np.concatenate([[0.0], b.heights]))
    for theta in (0.01, -0.02):
        q = rng.normal(size=5) * 0.02 * np.sqrt(b.mass.sum())
        x = np.concatenate([[theta], q, np.zeros(6)])
        u = hs.shapes @ q
        drop = np.cumsum(np.diff(np.concatenate([[0.0], u])) ** 2 / (2.0 * dh))
        strain = 0.5 * u @ el.stiffness @ u
        weight = G * (b.mass @ (s.half_width * abs(theta) - u * theta - b.heights * theta**2 / 2 - drop)
                      + s.mass * s.half_width * abs(theta))
        assert hs.potential_energy(x) == pytest.approx(strain + weight, rel=1e-11)


def test_default_is_the_papers_model_bit_for_bit():
    b = rf.uniform_building("shear", 10, 1.0)
    s = _foundation(b)
    assert s.gravity == "none" and s.building is b
    explicit = rf.Foundation(b, s.half_width, s.mass, gravity="none")
    for a, c in zip(s.generalized_matrices(), explicit.generalized_matrices()):
        assert np.array_equal(a, c)
    rec = _record("El Centro", 6.0)
    r1 = rf.simulate(s, rec, series=False)
    r2 = rf.simulate(with_gravity(with_gravity(s, "p-delta"), "none"), rec, series=False, gravity="none")
    assert (r1.theta_max, r1.roof_displacement_max, r1.base_shear_max) == (
        r2.theta_max, r2.roof_displacement_max, r2.base_shear_max)
    assert "gravity" not in r1.summary()


def test_system_file_key_and_round_trip():
    d = preset("section4-foundation")
    d["gravity"] = "p-delta"
    s = system_from_dict(d)
    assert s.gravity == "p-delta"
    back = system_from_dict(system_to_dict(s))
    assert back.gravity == "p-delta"
    np.testing.assert_array_equal(back.building.stiffness, s.building.stiffness)     # not applied twice
    d["gravity"] = "yes"
    with pytest.raises(InputError, match="gravity"):
        system_from_dict(d)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "rockflex", *args], capture_output=True, text=True,
                          timeout=300)


def test_cli_modes_and_simulate_take_gravity():
    plain = json.loads(_cli("modes", "section4-foundation", "--json").stdout)
    pd = json.loads(_cli("modes", "section4-foundation", "--json", "--gravity", "p-delta").stdout)
    assert pd["system"]["gravity"] == "p-delta" and "gravity" not in plain["system"]
    assert np.all(np.array(pd["fixed"]["frequencies"]) < np.array(plain["fixed"]["frequencies"]))
    assert pd["rocking"]["overturning_angle"] < plain["rocking"]["overturning_angle"]
    sim = _cli("simulate", "section4-foundation", "--record", "El Centro", "--json", "--gravity", "p-delta")
    assert sim.returncode == 0, sim.stderr
    doc = json.loads(sim.stdout)
    assert doc["gravity"] == "p-delta" and doc["energy_balance_error"] < 1e-9
    bad = _cli("modes", "section4-foundation", "--gravity", "maybe")
    assert bad.returncode == 2
    assert bad.stderr.strip().splitlines() == [bad.stderr.strip()] and bad.stderr.startswith("error: gravity")


# -- the OpenSees export ----------------------------------------------------------------

def test_opensees_p_delta_periods_equal_rockflex():
    pytest.importorskip("openseespy.opensees")
    from rockflex.opensees import model_script, run_model
    b = rf.uniform_building("shear", 4, 0.4)
    for s in (_foundation(b, 4.0), rf.Podium(b, 4, 1.5, 0.3, 2.5e3, 1e5)):
        pd = with_gravity(s, "p-delta")
        for system, option in ((s, "p-delta"), (pd, None)):           # the option, or the system's own
            path = _tmp_script(model_script(system, gravity=option), s.kind)
            periods = run_model(path)["periods"]
            np.testing.assert_allclose(periods, pd.building.modes.periods, rtol=1e-9)


def _tmp_script(text, name):
    import tempfile
    from pathlib import Path
    path = Path(tempfile.mkdtemp(prefix="rockflex-pdelta-")) / f"{name}.py"
    path.write_text(text)
    return path


def test_opensees_p_delta_time_history_agrees_with_rockflex(tmp_path):
    """A 7-story flexural building (T_1 = 0.7 s, h*_1/B = 5) on a foundation, the first
    10 s of Northridge (Sylmar) as recorded: OpenSees with --gravity p-delta at its
    default step against rockflex's full model with and without the P-Δ terms. The
    models agree within their known agreement (2 % on θ_max, docs/opensees.md) with
    gravity="p-delta", and OpenSees is much nearer to it than to gravity="none"."""
    pytest.importorskip("openseespy.opensees")
    from rockflex.opensees import export_opensees, run_model, write_record
    b = rf.uniform_building("flexural", 7, 0.7)
    s = _foundation(b, 5.0)
    rec = _record("Northridge", 10.0)
    os_ = run_model(export_opensees(s, tmp_path / "m.py", gravity="p-delta"),
                    write_record(rec, tmp_path / "nr.txt"), timeout=600)
    assert os_["gravity"] == "p-delta" and os_["uplifted"] and not os_["failed"]
    ours = {g: rf.simulate(s, rec, model="full", series=False, gravity=g) for g in ("none", "p-delta")}
    for key in ("theta_max", "roof_displacement_max"):
        near = abs(os_[key] / getattr(ours["p-delta"], key) - 1)
        far = abs(os_[key] / getattr(ours["none"], key) - 1)
        assert near < 0.02 and near < 0.5 * far, (key, near, far)


# -- the Fig 3 grid study ---------------------------------------------------------------

def test_fig3_grid_study_quick(tmp_path):
    """``python -m rockflex.paper.pdelta --quick``: the figure and the numbers; the
    fixed-base change of ω_1 agrees with first-order perturbation,
    ω²_pΔ ≈ ω² − φᵀk_Gφ / φᵀmφ (error of second order in k_G), and grows with T_1."""
    from rockflex.paper.pdelta import run
    doc = run(tmp_path, quick=True)
    assert (tmp_path / "pdelta-fig3.png").stat().st_size > 10_000
    assert json.loads((tmp_path / "pdelta-fig3.json").read_text()) == doc
    for kind, d in doc["buildings"].items():
        by_t = d["omega1_change_by_period"]
        fixed = np.array(by_t["fixed"])
        assert np.all(fixed < 0) and np.all(np.diff(fixed) < 0)
        for T, change in zip(by_t["periods"], fixed):
            b = rf.uniform_building(kind, 10, T)
            phi = b.modes.shapes[:, 0]                               # unit modal mass
            first_order = np.sqrt(1.0 - phi @ geometric_stiffness(b.mass, b.heights) @ phi
                                  / b.modes.frequencies[0] ** 2) - 1.0
            assert change == pytest.approx(first_order, rel=0.05, abs=1e-6)
