"""Sweeps (rockflex.studies.sweep): specifications, labeled results, chunked execution that is
bit-for-bit the same serially, on local processes and on a Dask cluster, and resuming an
interrupted sweep (a killed subprocess, and an injected failure)."""
from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import rockflex as rf
from rockflex.cli import spectrum_command
from rockflex.studies import executors
from rockflex.studies import sweep as sw

SYSTEM = {"building": {"kind": "shear", "stories": 10, "story_mass": 1e5}, "base": {"kind": "foundation"}}


def _write_records(folder: Path):
    """A two-column text record and a PEER .AT2 record (in g), 8 s at 0.01 s."""
    t = np.arange(0, 8, 0.01)
    a = 0.35 * np.sin(2 * np.pi * t / 0.8) * np.exp(-0.25 * t) + 0.05 * np.sin(2 * np.pi * t / 0.23)
    np.savetxt(folder / "a.txt", np.column_stack([t, a]), header="time [s], acceleration [g]")
    b = 0.45 * np.sin(2 * np.pi * t / 1.5) * np.exp(-0.2 * t)
    lines = ["PEER NGA STRONG MOTION DATABASE RECORD", "Synthetic, 1/1/2000, Station X, 000",
             "ACCELERATION TIME SERIES IN UNITS OF G", f"NPTS=  {b.size}, DT=   .0100 SEC"]
    lines += ["  ".join(f"{v:.7E}" for v in b[i:i + 5]) for i in range(0, b.size, 5)]
    (folder / "b.AT2").write_text("\n".join(lines) + "\n")


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    _write_records(d)
    return d


def example_spec(**over):
    spec = {"system": json.loads(json.dumps(SYSTEM)),
            "sweep": {"period": [0.5, 1.0, 2.0], "aspect_ratio": {"start": 3, "stop": 9, "num": 4}},
            "records": {"files": ["a.txt", "b.AT2"], "scale": 1.0},
            "model": {"kind": "surrogate", "modes": 1}}
    spec.update(over)
    return spec


@pytest.fixture(scope="module")
def serial(folder):
    return sw.run_sweep(example_spec(), base_dir=folder, workers=1)


def test_example_form_and_labels(serial, folder):
    ds = serial
    assert ds["theta_max"].dims == ("period", "aspect_ratio", "record")
    assert ds["aspect_ratio"].values.tolist() == [3.0, 5.0, 7.0, 9.0]
    assert ds["record"].values.tolist() == ["a", "b"]
    for v in ("theta_max", "theta_ratio", "roof_displacement_max", "roof_drift_ratio",
              "base_shear_coefficient", "overturned", "uplifts"):
        assert v in ds
    # every grid point is the engine's own answer, derived ratios as documented
    rec = rf.read_record(folder / "b.AT2")
    system = rf.system_from_dict({"building": dict(SYSTEM["building"], period=1.0),
                                  "base": {"kind": "foundation", "aspect_ratio": 7.0}})
    resp = rf.simulate(system, rec, model="surrogate", modes=1, series=False, energy=False)
    point = ds.sel(period=1.0, aspect_ratio=7.0, record="b")
    assert float(point["theta_max"]) == resp.theta_max
    assert int(point["uplifts"]) == resp.uplifts
    assert float(point["theta_ratio"]) == resp.theta_max / system.overturning_angle
    assert float(point["roof_drift_ratio"]) == resp.roof_displacement_max / system.building.heights[-1]
    assert float(point["base_shear_coefficient"]) == resp.base_shear_max / (system.building.total_mass * rf.G)
    assert np.allclose(ds["T1"].values, ds["period"].values[:, None])
    p = np.sqrt(-system.p2)
    assert float(point["p_over_omega1"]) == pytest.approx(p / (2 * np.pi / 1.0))
    assert float(ds["pga"].sel(record="b")) == rec.pga / rf.G


def test_summary_statistics(serial):
    s = sw.summarize(serial)
    assert s["theta_ratio"].dims == ("quantile", "period", "aspect_ratio")
    vals = serial["roof_drift_ratio"].values
    assert np.allclose(s["roof_drift_ratio"].sel(quantile=0.5).values, np.median(vals, axis=-1))
    assert np.allclose(s["roof_drift_ratio"].sel(quantile=0.84).values, np.percentile(vals, 84, axis=-1))
    assert np.array_equal(s["overturned_fraction"].values, serial["overturned"].values.mean(axis=-1))


def test_local_processes_and_dask_equal_serial(serial, folder):
    from distributed import Client, LocalCluster

    procs = sw.run_sweep(example_spec(chunk_size=5), base_dir=folder, workers=2)
    xr.testing.assert_identical(procs.drop_attrs(), serial.drop_attrs())     # other chunks, same numbers
    spec = sw.spec_from_dict(example_spec(), base_dir=folder)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        ds = sw.run_sweep(spec, client=client)
    xr.testing.assert_identical(ds, serial)
    for name in ds.data_vars:
        assert np.array_equal(ds[name].values, serial[name].values, equal_nan=ds[name].dtype.kind == "f")


def test_resume_after_kill(serial, folder, tmp_path):
    """A sweep killed (SIGKILL) after its first chunks keeps them, and a rerun computes
    only the missing chunks, with the same result as an uninterrupted run."""
    spec = example_spec(chunk_size=1)
    spec["records"]["files"] = [str(folder / "a.txt"), str(folder / "b.AT2")]
    spec["sweep"]["damping"] = [0.02, 0.035, 0.05, 0.065]          # 96 chunks of one analysis
    (tmp_path / "spec.json").write_text(json.dumps(spec))
    out = tmp_path / "out"
    code = ("from rockflex.studies.sweep import run_sweep\n"
            f"run_sweep({str(tmp_path / 'spec.json')!r}, out={str(out)!r}, workers=1)\n")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    chunks = out / "chunks"
    deadline = time.monotonic() + 120
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            if chunks.is_dir() and len(list(chunks.glob("chunk-*.nc"))) >= 2:
                break
            time.sleep(0.005)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    err = proc.stderr.read().decode()[-2000:]
    proc.stderr.close()
    done = sorted(chunks.glob("chunk-*.nc"))
    assert 2 <= len(done) < 96, err
    before = {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in done}
    ds, info = sw.run_spectrum(sw.load_spec(tmp_path / "spec.json"), out=out, workers=1)
    assert info["reused_chunks"] == len(done) and info["computed_chunks"] == 96 - len(done)
    for p in done:                                    # nothing finished was touched
        assert (p.stat().st_mtime_ns, p.read_bytes()) == before[p.name]
    xr.testing.assert_identical(ds.drop_attrs(), sw.run_sweep(tmp_path / "spec.json", workers=1).drop_attrs())
    xr.testing.assert_identical(ds.sel(damping=0.05, drop=True).drop_attrs(), serial.drop_attrs())


def test_resume_after_failure(serial, folder, tmp_path):
    spec = sw.spec_from_dict(example_spec(chunk_size=4), base_dir=folder)
    out = tmp_path / "out"
    with pytest.raises(executors.InjectedFailure):          # two chunks written, then a failure
        sw.run_spectrum(spec, out=out, executor=executors.get_executor("serial", fail_after=2))
    assert len(list((out / "chunks").glob("chunk-*.nc"))) == 2
    # a half-written temporary file and a corrupt chunk are recomputed, not trusted
    (out / "chunks" / ".chunk-00003.nc.tmp").write_bytes(b"partial")
    (out / "chunks" / "chunk-00004.nc").write_bytes(b"not netcdf")
    ds, info = sw.run_spectrum(spec, out=out, workers=2)
    assert info["reused_chunks"] == 2 and info["computed_chunks"] == 4
    xr.testing.assert_identical(ds.drop_attrs(), serial.drop_attrs())
    _, again = sw.run_spectrum(spec, out=out, workers=1)
    assert again["computed_chunks"] == 0 and again["reused_chunks"] == 6
    # the same folder for another sweep is refused
    other = sw.spec_from_dict(example_spec(chunk_size=4, model="full"), base_dir=folder)
    with pytest.raises(rf.InputError, match="another sweep") as exc:
        sw.run_spectrum(other, out=out, workers=1)
    assert exc.value.field == "out"


def test_spectrum_command_files(folder, tmp_path):
    spec = example_spec()
    spec["records"]["files"] = [str(folder / "a.txt"), str(folder / "b.AT2")]
    spec["sweep"]["damping"] = [0.02, 0.05]
    path = tmp_path / "spec.toml"
    path.write_text(_toml(spec))
    out = tmp_path / "out"
    doc = spectrum_command(path, out, workers=1, progress=False)
    assert doc["analyses"] == 48 and doc["computed_chunks"] == doc["chunks"]
    for name in ("spectrum.nc", "summary.nc", "spectra-damping0.02.png",
                 "spectra-dimensionless-damping0.05.png"):
        assert (out / name).is_file(), name
    ds = xr.open_dataset(out / "spectrum.nc")
    assert ds["theta_max"].dims == ("damping", "period", "aspect_ratio", "record")
    assert ds["overturned"].dtype == bool
    direct = sw.run_sweep(path, workers=1)
    xr.testing.assert_identical(ds.load(), direct)
    ds.close()
    summary = xr.open_dataset(out / "summary.nc")
    assert "overturned_fraction" in summary and summary.sizes["quantile"] == 3
    summary.close()
    again = spectrum_command(path, out, workers=2, progress=False, figures=False)
    assert again["computed_chunks"] == 0 and again["reused_chunks"] == doc["chunks"]


def _toml(spec) -> str:
    def value(v):
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{" + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + "}"
        return repr(v)
    return "\n".join(f"{k} = {value(v)}" for k, v in spec.items()) + "\n"


def test_python_arguments_and_pulses():
    recs = [rf.sine_pulse(0.5, 2.0, dt=0.01, duration=4.0), rf.ricker(0.8, 3.0, dt=0.01, duration=5.0)]
    ds = sw.run_sweep(system="section3-podium", sweep={"period": [0.6, 1.2], "scale": [0.5, 1.0]},
                      records=recs, model="full", workers=1)
    assert ds["theta_max"].dims == ("period", "scale", "record")
    system = rf.system_from_dict(dict(rf.preset("section3-podium"),
                                      building=dict(rf.preset("section3-podium")["building"], period=1.2)))
    r = rf.simulate(system, recs[1], model="full", scale=0.5, series=False, energy=False)
    assert float(ds["theta_max"].sel(period=1.2, scale=0.5, record=recs[1].name)) == r.theta_max
    pulses = sw.run_sweep(system=SYSTEM, sweep={"period": 1.0, "aspect_ratio": [4, 6]},
                          records={"pulse": {"kind": ["sine", "cycloidal-b"], "period": [0.5, 1.0, 2.0],
                                             "amplitude": [0.3]}},
                          workers=1)
    assert pulses["theta_max"].dims == ("period", "aspect_ratio", "pulse_amplitude", "pulse_period", "record")
    assert pulses["record"].values.tolist() == ["sine", "cycloidal-b"]
    p = float(pulses["p"].sel(period=1.0, aspect_ratio=4))
    ratio = float(pulses["omega_p_over_p"].sel(period=1.0, aspect_ratio=4, pulse_period=2.0))
    assert ratio == pytest.approx(np.pi / p)
    s = rf.system_from_dict({"building": dict(SYSTEM["building"], period=1.0),
                             "base": {"kind": "foundation", "aspect_ratio": 6}})
    r = rf.simulate(s, rf.sine_pulse(0.5, 0.3 * rf.G, dt=0.005), series=False, energy=False)
    got = float(pulses["theta_max"].sel(period=1.0, aspect_ratio=6, pulse_amplitude=0.3, pulse_period=0.5,
                                        record="sine"))
    assert got == pytest.approx(r.theta_max, rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("change, field", [
    ({"chunksize": 3}, "chunksize"),
    ({"sweep": {"periods": [1.0]}}, "sweep.periods"),
    ({"sweep": {"period": {"start": 0.5, "stop": 2}}}, "sweep.period.num"),
    ({"sweep": {"period": {"start": 0.5, "stop": 2, "num": 3, "step": 1}}}, "sweep.period.step"),
    ({"sweep": {"period": [0.5, -1.0]}}, "sweep.period[1]"),
    ({"sweep": {"period": [1.0, 1.0]}}, "sweep.period"),
    ({"sweep": {"period": ["fast"]}}, "sweep.period[0]"),
    ({"sweep": {"stories": [5.5], "aspect_ratio": [4]}}, "sweep.stories[0]"),
    ({"sweep": {"damping": [1.2]}}, "sweep.damping"),
    ({"sweep": {"base.kind": ["podium"]}}, "sweep.base.kind"),
    ({"sweep": {"period": [1.0], "building.period": [2.0]}}, "sweep.building.period"),
    ({"sweep": {"period": [1.0], "aspect_ratio": [4], "base.half_width": [2.0]}}, "sweep.aspect_ratio"),
    ({"sweep": {"period": [1.0]}}, "system.base.half_width"),          # aspect ratio neither given nor swept
    ({"sweep": {"period": [1.0], "aspect_ratio": [4], "base.mass": [-1.0]}}, "system.base.mass"),
    ({"records": {"files": ["missing.txt"]}}, "records.files[0]"),
    ({"records": {"file": ["a.txt"]}}, "records.file"),
    ({"records": {"suite": "mid-field"}}, "records.suite"),
    ({"records": {"names": ["FF99z"]}}, "records.names[0]"),
    ({"records": {"files": ["a.txt"], "units": "ft/s2"}}, "records.units"),
    ({"records": {"files": ["a.txt"], "scale": -1}}, "records.scale"),
    ({"records": {}}, "records"),
    ({"records": {"files": ["a.txt"], "pulse": {"period": [1], "amplitude": [1]}}}, "records.files"),
    ({"records": {"pulse": {"kind": "square", "period": [1], "amplitude": [1]}}}, "records.pulse.kind"),
    ({"records": {"pulse": {"period": [1]}}}, "records.pulse.amplitude"),
    ({"records": {"pulse": {"period": [0.05], "amplitude": [1], "dt": 0.01}}}, "records.pulse.dt"),
    ({"model": {"kind": "exact"}}, "model.kind"),
    ({"model": {"kind": "surrogate", "modes": 11}}, "model.modes"),
    ({"model": {"kind": "full", "modes": 3}}, "model.modes"),
    ({"model": {"type": "full"}}, "model.type"),
    ({"fragility": {"ladder": 1.0}}, "fragility.ladder"),
    ({"fragility": {"tolerance": 0.1}}, "fragility.tolerance"),
    ({"chunk_size": 0}, "chunk_size"),
])
def test_spec_errors(folder, change, field):
    spec = example_spec()
    spec.update(change)
    with pytest.raises(rf.InputError) as exc:
        sw.spec_from_dict(spec, base_dir=folder)
    assert exc.value.field == field, str(exc.value)


def test_spec_file_errors(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"system": ')
    with pytest.raises(rf.InputError, match="malformed JSON") as exc:
        sw.load_spec(bad)
    assert exc.value.field == "spec"
    with pytest.raises(rf.InputError) as exc:
        sw.load_spec(tmp_path / "nope.json")
    assert exc.value.field == "spec"
    custom = {"building": {"kind": "custom", "mass": [1e5, 1e5], "stiffness": [[2e8, -1e8], [-1e8, 1e8]],
                           "heights": [3.0, 6.0]}, "base": {"kind": "foundation", "aspect_ratio": 3}}
    with pytest.raises(rf.InputError) as exc:
        sw.spec_from_dict({"system": custom, "sweep": {"stories": [2, 3]}, "records": {"names": ["FF01a"]}})
    assert exc.value.field == "sweep.stories"


@pytest.mark.parametrize("base, model, overturning", [
    ("section3-foundation", "surrogate", "free-motion"),
    ("section3-podium", "full", "free-motion"),
    ("section3-foundation", "full", "threshold"),
])
def test_batched_chunks_equal_unbatched_bit_for_bit(base, model, overturning):
    """A chunk's analyses on one system run as one compiled batch (simulate.run_records);
    every field must equal, bit for bit, one run_hybrid call per analysis. The grid holds
    what takes the batch off its fast path: two record steps (two groups), scales (a factor
    on the record), runs that overturn at the bound, and free-motion runs that end
    undecided and need a tail of zero input (run again alone)."""
    from rockflex.studies.plan import make_plan
    from rockflex.studies.tasks import compute_chunk
    recs = [rf.sine_pulse(0.5, 2.0, dt=0.01, duration=4.0), rf.ricker(0.8, 3.0, dt=0.005, duration=5.0),
            rf.sine_pulse(1.2, 1.5, dt=0.01, duration=3.0)]
    sweep = {"period": [0.4, 1.0], "scale": [0.3, 1.0, 2.5, 6.0, 25.0]}
    spec = sw.spec_from_dict({"system": base, "sweep": sweep,
                              "records": recs, "model": {"kind": model, "overturning": overturning},
                              "chunk_size": 7})
    plan = make_plan(spec, "response")
    records = tuple(spec.records)
    batched = [compute_chunk(plan, records, c) for c in range(plan.n_chunks)]
    alone = [compute_chunk(plan, records, c, batched=False) for c in range(plan.n_chunks)]
    for a, b in zip(batched, alone):
        assert a.keys() == b.keys()
        for name in a:
            assert a[name].dtype == b[name].dtype
            assert np.array_equal(a[name], b[name], equal_nan=True), name
    over = np.concatenate([c["overturned"] for c in alone])
    assert over.any() and not over.all()            # the grid reaches both verdicts


def test_a_chunk_runs_its_systems_on_records_laid_out_once():
    """A chunk that holds several systems on the same records lays them end to end once
    (simulate.RecordBatch) and runs every system on that one batch: the results must be
    those of one run_hybrid call per analysis, bit for bit, and those of run_records on the
    records themselves."""
    from rockflex.simulate import RecordBatch, model_system, run_records
    from rockflex.studies.plan import make_plan
    from rockflex.studies.spec import build_system
    from rockflex.studies.tasks import compute_chunk
    recs = [rf.sine_pulse(0.5, 2.0, dt=0.01, duration=4.0), rf.ricker(0.8, 3.0, dt=0.005, duration=5.0),
            rf.sine_pulse(1.2, 1.5, dt=0.01, duration=3.0)]
    spec = sw.spec_from_dict({"system": "section3-foundation", "sweep": {"period": [0.3, 0.7, 1.5]},
                              "records": recs, "chunk_size": 9})
    plan = make_plan(spec, "response")
    assert plan.n_chunks == 1                        # three systems in one chunk, on the same loads
    records = tuple(spec.records)
    batched, alone = compute_chunk(plan, records, 0), compute_chunk(plan, records, 0, batched=False)
    for name in batched:
        assert np.array_equal(batched[name], alone[name], equal_nan=True), name
    assert batched["uplifts"].any()                  # the records rock the systems
    batch = RecordBatch(records, [1.0, 2.0, 0.5])
    for i in range(3):
        hs = model_system(build_system(spec, (i,)), spec.model, spec.modes)
        once, each = run_records(hs, batch), run_records(hs, list(records), [1.0, 2.0, 0.5])
        for name in once:
            assert np.array_equal(once[name], each[name], equal_nan=True), name
    with pytest.raises(rf.InputError, match="factors"):     # a batch's factors are its own
        run_records(hs, batch, [1.0, 1.0, 1.0])


def test_systems_set_up_together_get_the_steps_of_one_at_a_time():
    """A chunk sets up its systems together (simulate.set_up_steps): their eigen-
    decompositions as stacks (model.hybrid.decompose) and their step coefficients in one
    pass (engine.coefficients.nominal_steps). Every array must be that of the system set
    up alone, bit for bit, with and without the energy forms, over systems of different
    sizes (2DOFs of two widths, a 3-mode and a full podium)."""
    from rockflex.engine.coefficients import nominal_step, nominal_steps
    from rockflex.io.systems import load_system
    from rockflex.model.hybrid import HybridSystem, decompose

    def systems():
        from rockflex.io.systems import preset, system_from_dict
        wide = system_from_dict({**preset("section3-foundation"),
                                 "base": {"kind": "foundation", "aspect_ratio": 3.0, "mass": 1e5}})
        foundation, podium = load_system("section3-foundation"), load_system("section3-podium")
        return [HybridSystem(foundation, 1), HybridSystem(podium, 3), HybridSystem(wide, 1),
                HybridSystem(podium, None)]
    hss, alone = systems(), systems()
    decompose(hss + hss[:1])
    for together, one in zip(hss, alone):
        for a, b in zip(together.eigen(), one.eigen()):
            assert np.array_equal(a, b) and a.shape == b.shape
    for energy in (False, True):
        together = nominal_steps([hs.kernel_arrays() for hs in hss], 0.01, energy,
                                 [hs.damping_diag for hs in hss])
        for hs, step in zip(hss, together):
            alone = nominal_step(hs.kernel_arrays(), 0.01, energy, hs.damping_diag)
            for name, a, b in zip(step._fields, step, alone):
                assert np.array_equal(a, b), name
                assert np.shape(a) == np.shape(b), name


@pytest.mark.parametrize("base, model", [("section3-foundation", "surrogate"), ("section3-podium", "full")])
def test_systems_that_share_their_rest_phase_run_it_once_bit_for_bit(base, model, monkeypatch):
    """Systems that differ only in their base (aspect ratio, base mass) share the rest
    phase: its motion from rest is taken once for all of them (simulate.SharedRest) and
    each leaves it at the first step its own fast path refuses. Every field must equal,
    bit for bit, one run_hybrid call per analysis. The records leave it early, late
    (the slender bases uplift first) and never; one has uneven steps (the shared motion
    ends at the first step that is not nominal) and one starts above the threshold of the
    slenderest base (it uplifts at its first sample)."""

    from rockflex.studies.plan import make_plan
    from rockflex.studies.tasks import compute_chunk
    uneven_t = np.concatenate([np.arange(0.0, 2.0, 0.01), 2.0 + np.cumsum(np.full(150, 0.013))])
    uneven = rf.Record(uneven_t, 2.5 * np.sin(2 * np.pi * uneven_t / 0.9), name="uneven")
    t = np.arange(0.0, 3.0, 0.01)
    jolt = rf.Record(t, np.where(t < 0.2, 6.0, 0.0) * np.cos(t), name="starts above")
    recs = [rf.sine_pulse(0.5, 2.0, dt=0.01, duration=4.0), rf.ricker(0.8, 3.0, dt=0.01, duration=5.0),
            rf.sine_pulse(1.2, 0.3, dt=0.01, duration=3.0), uneven, jolt]
    if "foundation" in base:
        sweep = {"period": [0.4, 1.0], "aspect_ratio": [2.0, 4.0, 7.0, 11.0], "base.mass": [5e4, 2e5]}
    else:
        sweep = {"period": [0.4, 1.0], "aspect_ratio": [2.0, 4.0, 7.0], "base.gamma": [5.0, 10.0]}
    spec = sw.spec_from_dict({"system": base, "sweep": sweep, "records": recs,
                              "model": {"kind": model}, "chunk_size": 40})
    plan = make_plan(spec, "response")
    records = tuple(spec.records)
    made = _count_shared_rests(monkeypatch)
    batched = [compute_chunk(plan, records, c) for c in range(plan.n_chunks)]
    alone = [compute_chunk(plan, records, c, batched=False) for c in range(plan.n_chunks)]
    for a, b in zip(batched, alone):
        for name in a:
            assert np.array_equal(a[name], b[name], equal_nan=True), name
    assert made                                      # the rest phase was shared ...
    for shared in made:                              # ... to each record's end or its first uneven step
        for (_, members, *_), (_, _, limits) in zip(shared.batch.groups, shared.groups):
            steps = [shared.batch.records[i].time.size - 1 for i in members]
            names = [shared.batch.records[i].name for i in members]
            assert list(limits) == [199 if name == "uneven" else n for name, n in zip(names, steps)]
    ups = np.concatenate([c["uplifts"] for c in alone])
    assert ups.any() and not ups.all()               # ... and left by some systems, not by others


def test_a_chunk_takes_the_rest_phase_the_chunk_before_it_ended_on(monkeypatch):
    """Chunks that cut through the systems of one building: the next chunk in a thread
    starts from the records laid out and the motion from rest that the last one ended on
    (studies.tasks._CARRIED), so the rest phase is taken once per building; results bit for
    bit those of run_hybrid per analysis, whatever the order the chunks run in."""

    from rockflex.studies import tasks
    from rockflex.studies.plan import make_plan
    recs = [rf.sine_pulse(0.5, 2.0, dt=0.01, duration=4.0), rf.ricker(0.8, 3.0, dt=0.01, duration=5.0),
            rf.sine_pulse(1.2, 0.3, dt=0.01, duration=3.0)]
    sweep = {"period": [0.4, 1.0], "aspect_ratio": [2.0, 4.0, 7.0, 11.0]}
    spec = sw.spec_from_dict({"system": "section3-foundation", "sweep": sweep, "records": recs,
                              "chunk_size": 9})      # three systems a chunk: chunks 1 and 2 cut the buildings
    plan = make_plan(spec, "response")
    records = tuple(spec.records)
    made = _count_shared_rests(monkeypatch)
    tasks._CARRIED.__dict__.clear()
    in_order = [tasks.compute_chunk(plan, records, c) for c in range(plan.n_chunks)]
    assert plan.n_chunks == 3 and len(made) == 2     # once per building
    tasks._CARRIED.__dict__.clear()
    backwards = [tasks.compute_chunk(plan, records, c) for c in reversed(range(plan.n_chunks))][::-1]
    alone = [tasks.compute_chunk(plan, records, c, batched=False) for c in range(plan.n_chunks)]
    for a, b, c in zip(in_order, backwards, alone):
        for name in a:
            assert np.array_equal(a[name], c[name], equal_nan=True), name
            assert np.array_equal(b[name], c[name], equal_nan=True), name
    other = [rf.sine_pulse(0.5, 2.0, dt=0.01, duration=4.0) for _ in recs]   # equal records, other objects
    fresh = tasks.compute_chunk(plan, tuple(other), 0)
    assert fresh["theta_max"].shape == in_order[0]["theta_max"].shape
    assert not np.array_equal(fresh["theta_max"], in_order[0]["theta_max"])  # not the carried records


def _count_shared_rests(monkeypatch) -> list:
    """The SharedRest objects made from now on (simulate.SharedRest spied on), in a list."""
    import importlib
    simulate = importlib.import_module("rockflex.simulate")      # the module, not rf.simulate
    made = []
    real = simulate.SharedRest.__init__

    def counting(self, hs, batch, reuse=None):
        real(self, hs, batch, reuse)
        made.append(self)
    monkeypatch.setattr(simulate.SharedRest, "__init__", counting)
    return made
