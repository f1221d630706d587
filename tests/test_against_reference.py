"""The engine against the independent solve_ivp integration of the physical-coordinate
equations (Eq 3 / Eq 20, tests/reference.py): three buildings, two real records, both
bases, and an overturning case."""
import numpy as np
import pytest

import rockflex as rf
from conftest import nonuniform_custom
from reference import reference_response

SECONDS = 12.0          # of each record: keeps the reference (restarted at every sample) quick


def _base_dict(s):
    if s.kind == "foundation":
        return {"kind": "foundation", "half_width": s.half_width, "mass": s.mass}
    return {"kind": "podium", "columns": s.columns, "column_half_height": s.column_half_height,
            "column_half_width": s.column_half_width, "column_mass": s.column_mass, "cap_mass": s.cap_mass}


def _buildings():
    return {
        "shear10": rf.uniform_building("shear", 10, 1.0),
        "flexural8": rf.uniform_building("flexural", 8, 0.7),
        "custom6": nonuniform_custom(6, seed=11, period=0.6),
    }


def _system(building, base):
    if base == "foundation":
        return rf.Foundation(building, building.modes.effective_height[0] / 5.0, building.mass.mean())
    cap = building.total_mass / building.stories
    return rf.Podium(building, 4, 1.5, 0.3, cap / 40.0, cap)


def _record(name, scale):
    rec = rf.get_record(name)
    n = int(round(SECONDS / rec.dt)) + 1
    return rf.Record(rec.time[:n], rec.acceleration[:n] * scale, name=name)


@pytest.mark.parametrize("record, scale", [("El Centro", 1.0), ("Northridge", 1.0)])
@pytest.mark.parametrize("base", ["foundation", "podium"])
@pytest.mark.parametrize("bname", ["shear10", "flexural8", "custom6"])
def test_engine_matches_independent_integration(bname, base, record, scale):
    b = _buildings()[bname]
    s = _system(b, base)
    rec = _record(record, scale * (0.7 if base == "podium" else 1.0))
    ours = rf.simulate(s, rec, model="full", series=False)
    ref = reference_response(b.mass, b.stiffness, b.damping_matrix, b.heights, _base_dict(s), rec.time,
                             rec.acceleration, rest_velocity=ours.hybrid.rest_velocity,
                             rest_amplitude=ours.hybrid.rest_amplitude)
    assert ours.overturned == ref["overturned"]
    assert ours.uplifts > 0
    assert ours.theta_max == pytest.approx(ref["theta_max"], rel=1e-6)
    assert ours.roof_displacement_max == pytest.approx(ref["roof_displacement_max"], rel=1e-6)
    if base == "foundation":
        assert (ours.uplifts, ours.impacts) == (ref["uplifts"], ref["impacts"])
    assert ours.energy_balance_error < 1e-6


def test_overturning_matches_independent_integration():
    b = _buildings()["shear10"]
    s = _system(b, "podium")
    rec = _record("Northridge", 1.0)
    # the reference integrator stops at the first |θ| = θ_ov: the threshold rule
    ours = rf.simulate(s, rec, model="full", series=False, overturning="threshold")
    ref = reference_response(b.mass, b.stiffness, b.damping_matrix, b.heights, _base_dict(s), rec.time,
                             rec.acceleration, rest_velocity=ours.hybrid.rest_velocity,
                             rest_amplitude=ours.hybrid.rest_amplitude)
    assert ours.overturned and ref["overturned"]
    assert ours.overturning_time == pytest.approx(ref["overturning_time"], abs=1e-6)
    assert ours.roof_displacement_max == pytest.approx(ref["roof_displacement_max"], rel=1e-6)


@pytest.mark.parametrize("base", ["foundation", "podium"])
def test_modes_without_participation_are_integrated(base):
    """A building whose first mode is a rigid translation (every floor tied to the
    ground by one spring, and to every other floor): modes 2 and 3 have Γ_n = 0 to
    round-off, so the paper's D_n = q_n/Γ_n does not exist for them. They take no ground
    motion at rest; on a foundation the rocking drives them (Φᵀ m h ≠ 0), on a podium
    (lever 2H, uniform) nothing does. The engine integrates them in q coordinates and
    matches the reference."""
    m = np.array([1.0e5, 1.0e5, 1.0e5])
    K = 2.0e7 * (np.eye(3) + (3.0 * np.eye(3) - np.ones((3, 3))))
    b = rf.Building(m, K, np.array([3.0, 6.0, 9.0]), 0.05).with_period(0.5)
    md = b.modes
    assert np.all(np.abs(md.gamma[1:]) < 1e-9 * abs(md.gamma[0]))
    s = _system(b, base)
    coupled = base == "foundation"
    assert np.all((np.abs(s.shape_coupling[1:]) > 1e-3 * abs(s.shape_coupling[0])) == coupled)
    rec = _record("El Centro", 1.0 if base == "foundation" else 0.7)
    ours = rf.simulate(s, rec, model="full")
    ref = reference_response(b.mass, b.stiffness, b.damping_matrix, b.heights, _base_dict(s), rec.time,
                             rec.acceleration, rest_velocity=ours.hybrid.rest_velocity,
                             rest_amplitude=ours.hybrid.rest_amplitude)
    assert ours.uplifts > 0 and not ours.overturned
    assert ours.theta_max == pytest.approx(ref["theta_max"], rel=1e-6)
    assert ours.roof_displacement_max == pytest.approx(ref["roof_displacement_max"], rel=1e-6)
    if base == "foundation":
        assert (ours.uplifts, ours.impacts) == (ref["uplifts"], ref["impacts"])
    assert ours.energy_balance_error < 1e-6
    assert np.all(np.isfinite(ours.D))
    higher = np.abs(ours.q[:, 1:]).max() / np.abs(ours.q[:, 0]).max()
    assert higher > 1e-3 if coupled else higher < 1e-9


@pytest.mark.parametrize("name, k", [("section4-foundation", 1), ("section4-foundation", 10),
                                     ("section4-podium", 1), ("section4-podium", 4)])
def test_matrix_exponential_propagation_matches_the_eigenbasis(name, k):
    """The expm fallback (every phase by the exponential of its augmented matrix)
    against the eigenbasis on well-conditioned systems: two independent propagations."""
    from rockflex.simulate import run_hybrid
    s = rf.load_system(name)
    rec = _record("El Centro", 1.0)
    eig = run_hybrid(rf.HybridSystem(s, k, propagation="eigen"), rec, series=False)
    dense = run_hybrid(rf.HybridSystem(s, k, propagation="expm"), rec, series=False)
    assert dense.hybrid.dense.all() and not eig.hybrid.dense.any()
    assert (dense.uplifts, dense.impacts, dense.overturned) == (eig.uplifts, eig.impacts, eig.overturned)
    for field in ("theta_max", "roof_displacement_max", "base_shear_max"):
        assert getattr(dense, field) == pytest.approx(getattr(eig, field), rel=1e-9), field
    assert dense.energy_balance_error < 1e-6


def test_ill_conditioned_phase_falls_back_to_expm():
    """Damping a hair below critical makes the rest phase's eigenbasis nearly defective
    (cond > 1e8): that phase is advanced by matrix exponentials, the result says so,
    and it matches the reference."""
    b = rf.uniform_building("shear", 3, 0.5, damping=0.9999999999999999)
    s = _system(b, "foundation")
    rec = _record("Northridge", 1.5)
    with pytest.warns(rf.NumericalWarning, match="expm fallback"):
        ours = rf.simulate(s, rec, model="full", series=False)
    assert ours.hybrid.dense.tolist() == [True, False]
    assert any("expm fallback" in w for w in ours.warnings)
    ref = reference_response(b.mass, b.stiffness, b.damping_matrix, b.heights, _base_dict(s), rec.time,
                             rec.acceleration, rest_velocity=ours.hybrid.rest_velocity,
                             rest_amplitude=ours.hybrid.rest_amplitude)
    assert ours.uplifts > 0
    assert ours.theta_max == pytest.approx(ref["theta_max"], rel=1e-6)
    assert ours.roof_displacement_max == pytest.approx(ref["roof_displacement_max"], rel=1e-6)
    assert (ours.uplifts, ours.impacts) == (ref["uplifts"], ref["impacts"])
    assert ours.energy_balance_error < 1e-6


def test_propagation_is_checked():
    with pytest.raises(rf.InputError, match="propagation"):
        _ = rf.HybridSystem(rf.load_system("section4-foundation"), 1, propagation="taylor").dense
