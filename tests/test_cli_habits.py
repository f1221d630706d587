"""The command line's everyday habits: ``--version``, shell completion (typer's), ``--quiet``
on the long commands (no progress bar, nothing printed but errors), and an ``.xlsx`` beside
every CSV table (the spectrum summary, the fragility fits)."""
from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import rockflex as rf
from rockflex.cli import main
from rockflex.io.workbook import read_workbook

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"


def _run(args) -> tuple[int, str, str]:
    """(exit status, stdout, stderr) of one in-process ``rockflex`` call."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main([str(a) for a in args])
    return code, out.getvalue(), err.getvalue()


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(SRC)] + [p for p in [env.get("PYTHONPATH")] if p])
    return env


# --- --version --------------------------------------------------------------------------

def test_version_in_process():
    code, out, err = _run(["--version"])
    assert code == 0 and err == ""
    assert out.strip() == f"rockflex {rf.__version__}"


def test_version_from_the_shell():
    p = subprocess.run([sys.executable, "-m", "rockflex", "--version"], capture_output=True, text=True,
                       env=_env(), timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == f"rockflex {rf.__version__}"
    assert rf.__version__ != "0+unknown"          # read from the installed metadata


# --- shell completion -------------------------------------------------------------------

def test_show_completion_names_the_program():
    code, out, _ = _run(["--show-completion", "bash"])
    assert code == 0
    assert "_ROCKFLEX_COMPLETE=complete_bash" in out and "complete -o default -F" in out


@pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")
def test_bash_completes_commands_and_options(tmp_path):
    """The script typer prints, sourced in a real bash, completes a command name and an option."""
    exe = tmp_path / "rockflex"
    exe.write_text(f"#!/bin/sh\nexec {sys.executable} -m rockflex \"$@\"\n")
    exe.chmod(0o755)
    script = tmp_path / "complete.bash"
    code, out, _ = _run(["--show-completion", "bash"])
    script.write_text(out)
    env = _env()
    env["PATH"] = f"{tmp_path}{os.pathsep}{env['PATH']}"

    def complete(*words) -> list[str]:
        line = " ".join(words)
        cmd = (f"source {script}; COMP_WORDS=({line}); COMP_CWORD={len(words) - 1}; "
               f"_rockflex_completion rockflex; printf '%s\\n' \"${{COMPREPLY[@]}}\"")
        p = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, env=env, timeout=120)
        assert p.returncode == 0, p.stderr
        return [w for w in p.stdout.split("\n") if w]

    assert complete("rockflex", "spe") == ["spectrum"]
    assert set(complete("rockflex", "s")) == {"simulate", "spectrum"}
    assert "--quiet" in complete("rockflex", "assess", "--q")


# --- --quiet and the workbooks ----------------------------------------------------------

def _record(seed, n=1000, dt=0.01):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    env = (t / 2.0) ** 2 * np.exp(-t / 2.0)
    return np.column_stack([t, np.convolve(rng.standard_normal(n), np.ones(5) / 5, mode="same") * env * 3.0])


@pytest.fixture(scope="module")
def spectrum_runs(tmp_path_factory):
    """The same small spectrum with fragility, run loudly and with --quiet."""
    folder = tmp_path_factory.mktemp("habits")
    for i in range(3):
        np.savetxt(folder / f"r{i}.txt", _record(10 + i))
    spec = {"system": "section3-podium", "sweep": {"period": [0.5, 1.0], "aspect_ratio": [3.0, 5.0]},
            "records": {"files": [f"r{i}.txt" for i in range(3)], "units": "m/s2"},
            "fragility": {"rtol": 0.05, "method": "moments"}}
    (folder / "spec.json").write_text(json.dumps(spec))
    loud = _run(["spectrum", folder / "spec.json", "--out", folder / "loud", "--workers", "1"])
    quiet = _run(["spectrum", folder / "spec.json", "--out", folder / "quiet", "--workers", "1", "--quiet"])
    return folder, loud, quiet


def test_spectrum_quiet_prints_nothing(spectrum_runs):
    folder, loud, quiet = spectrum_runs
    assert loud[0] == 0 and quiet[0] == 0
    assert "wrote" in loud[1] and "spectrum" in loud[2]      # the loud run has its lines and its bar
    assert quiet[1] == "" and quiet[2] == ""
    assert sorted(p.name for p in (folder / "quiet").iterdir()) == \
        sorted(p.name for p in (folder / "loud").iterdir())


def test_summary_workbook_beside_its_csv(spectrum_runs):
    """summary.xlsx holds the rows of summary.csv; its medians and fractions are those of
    the per-record results in spectrum.nc, recomputed here with numpy."""
    out = spectrum_runs[0] / "quiet"
    header, rows = read_workbook(out / "summary.xlsx")["summary"]
    with open(out / "summary.csv", newline="") as fh:
        lines = list(csv.reader(fh))
    assert lines[0] == header and len(lines) - 1 == len(rows) == 4
    for row, line in zip(rows, lines[1:]):
        for value, text in zip(row, line):
            if isinstance(value, (int, float)) and not isinstance(value, bool):   # 3.0 reads back as 3
                assert value == pytest.approx(float(text), rel=5e-16, abs=0)
            else:
                assert str(value) == text or (value is None and text == "")
    ds = xr.open_dataset(out / "spectrum.nc").load()
    col = {name: i for i, name in enumerate(header)}
    for row in rows:
        p = ds.sel(period=row[col["period"]], aspect_ratio=row[col["aspect_ratio"]])
        theta = p["theta_max"].values
        assert row[col["theta_max_median"]] == pytest.approx(np.median(theta), rel=1e-12)
        assert row[col["theta_max_p84"]] == pytest.approx(np.quantile(theta, 0.84), rel=1e-12)
        assert row[col["overturned_fraction"]] == pytest.approx(p["overturned"].values.mean())
        assert row[col["records"]] == 3
    ds.close()


def test_fragility_workbook_beside_its_csvs(spectrum_runs):
    out = spectrum_runs[0] / "quiet"
    book = read_workbook(out / "fragility.xlsx")
    assert list(book) == ["fits", "records"]
    fr = xr.open_dataset(out / "fragility.nc").load()
    for sheet, name in (("fits", "fragility.csv"), ("records", "fragility-records.csv")):
        header, rows = book[sheet]
        with open(out / name, newline="") as fh:
            lines = list(csv.reader(fh))
        assert lines[0] == header and len(lines) - 1 == len(rows)
        for row, line in zip(rows, lines[1:]):
            for value, text in zip(row, line):
                if isinstance(value, float):        # the CSVs carry 8 digits, the workbook 16
                    assert value == pytest.approx(float(text), rel=1e-7)
    header, rows = book["fits"]
    col = {name: i for i, name in enumerate(header)}
    assert len(rows) == 4
    for row in rows:
        pt = fr.sel(period=row[col["period"]], aspect_ratio=row[col["aspect_ratio"]])
        assert row[col["median_pga"]] == pytest.approx(float(pt["median_pga"]), rel=1e-15)
        fit = rf.fit_lognormal(pt["pga_collapse"].values, method="moments")
        assert row[col["beta_pga"]] == pytest.approx(fit.beta, rel=1e-12)
    fr.close()


def test_assess_quiet_prints_nothing(tmp_path):
    spec = {"system": str(ROOT / "examples" / "shear-foundation.json"),
            "hazard": {"kind": "asce7", "SDS": 1.0, "SD1": 0.6, "TL": 8, "level": "MCE_R"},
            "records": {"suite": "far-field", "select": 11, "scaling": "asce7", "period_range": [0.12, 1.8]},
            "risk_category": "II", "model": "surrogate"}
    (tmp_path / "assess.json").write_text(json.dumps(spec))
    code, out, err = _run(["assess", tmp_path / "assess.json", "--out", tmp_path / "a", "--workers", "1",
                           "--quiet"])
    assert (code, out, err) == (0, "", "")
    assert (tmp_path / "a" / "assessment.xlsx").is_file() and (tmp_path / "a" / "records.csv").is_file()


def test_paper_quiet_prints_nothing(tmp_path, monkeypatch):
    """``paper --quiet`` over §3 alone (the public SECTIONS, cut to keep the test short)."""
    import rockflex.paper.report as report
    monkeypatch.setattr(report, "SECTIONS", report.SECTIONS[:1])
    code, out, err = _run(["paper", "--quick", "--no-suites", "--out", tmp_path / "p", "--quiet"])
    assert (code, out, err) == (0, "", "")
    assert (tmp_path / "p" / "results.json").is_file()


def test_quiet_still_reports_bad_input(tmp_path):
    code, out, err = _run(["spectrum", tmp_path / "missing.json", "--out", tmp_path / "o", "--quiet"])
    assert code == 2 and out == ""
    assert err.startswith("error: ") and len(err.strip().splitlines()) == 1
