"""Tests for rockflex.io.records: file reading, validation, FEMA P695 suites, pulses."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rockflex.constants import G
from rockflex.errors import InputError
from rockflex.io.records import (
    Record,
    cycloidal_pulse,
    get_record,
    list_records,
    load,
    read_record,
    ricker,
    sine_pulse,
    suite_records,
)

ACC_G = np.array([0.0, 1.25e-3, -2.5e-3, 0.1234567, -0.4258996, 3.0e-2, 0.0, -1.0e-4,
                  5.5e-5, 2.0e-1, -7.5e-3])
OLD_HEADER = ("PACIFIC ENGINEERING AND ANALYSIS STRONG-MOTION DATA\n"
              " IMPERIAL VALLEY 10/15/79 2316, EL CENTRO ARRAY 6, 230\n"
              " ACCELERATION TIME HISTORY IN UNITS OF G\n"
              " {n}    0.0100    NPTS, DT\n")
NEW_HEADER = ("PEER NGA STRONG MOTION DATABASE RECORD\n"
              "Imperial Valley-06, 10/15/1979, El Centro Array #6, 140\n"
              "ACCELERATION TIME SERIES IN UNITS OF G\n"
              "NPTS= {n:5d}, DT=   .0100 SEC\n")


def fortran(values, per_line=5) -> str:
    """Values in Fortran E15.7 style (leading '.' mantissa), ``per_line`` per line."""
    def e(x):
        if x == 0:
            return "  .0000000E+00"
        exp = math.floor(math.log10(abs(x))) + 1
        return f"{'-' if x < 0 else ' '}.{round(abs(x) / 10**exp * 1e7):07d}E{exp:+03d}"
    rows = [values[i:i + per_line] for i in range(0, len(values), per_line)]
    return "".join(" ".join(e(x) for x in row) + "\n" for row in rows)


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


# ----------------------------------------------------------------------------- AT2
@pytest.mark.parametrize("header", [OLD_HEADER, NEW_HEADER], ids=["old", "new"])
def test_at2_round_trip(tmp_path, header):
    path = write(tmp_path, "RSN181_IMPVALL.AT2", header.format(n=ACC_G.size) + fortran(ACC_G))
    rec = read_record(path)
    assert rec.name == "RSN181_IMPVALL"
    assert rec.npts == ACC_G.size and rec.dt == pytest.approx(0.01)
    assert rec.time[0] == 0.0 and rec.duration == pytest.approx(0.01 * (ACC_G.size - 1))
    np.testing.assert_allclose(rec.acceleration, ACC_G * G, rtol=1e-6, atol=1e-12)
    assert rec.acceleration.dtype == np.float64 and rec.time.dtype == np.float64
    assert rec.event.lower() == "imperial valley" or rec.event == "Imperial Valley-06"
    assert "el centro array" in rec.station.lower()


def test_at2_detected_by_content_and_fortran_variants(tmp_path):
    # no .AT2 suffix; D exponents, glued E-fields and a comma-separated line
    body = "0.1000D+00 -0.2000D-01\n0.1000E-01-0.5000E-02, 0.3E+00\n"
    path = write(tmp_path, "motion.txt", NEW_HEADER.format(n=5) + body)
    rec = read_record(path, scale=2.0)
    np.testing.assert_allclose(rec.acceleration / (2 * G), [0.1, -0.02, 0.01, -0.005, 0.3])


def test_at2_scale_and_npts_mismatch(tmp_path):
    good = write(tmp_path, "a.AT2", OLD_HEADER.format(n=ACC_G.size) + fortran(ACC_G))
    assert read_record(good, scale=0.5).pga == pytest.approx(0.5 * G * np.abs(ACC_G).max())
    bad = write(tmp_path, "b.AT2", OLD_HEADER.format(n=ACC_G.size + 1) + fortran(ACC_G))
    with pytest.raises(InputError, match=r"^record: AT2 header says NPTS = 12 but 11 values"):
        read_record(bad)


@pytest.mark.parametrize("lines, match", [
    (["TITLE", "EVENT, 1/1/2000, STA, 0"], "expected 4 header lines"),
    (["TITLE", "EVENT", "VELOCITY TIME SERIES IN CM/S", "NPTS= 3, DT= .01 SEC"], "line 3"),
    (["TITLE", "EVENT", "ACCELERATION TIME SERIES IN UNITS OF G", "garbage"],
     "line 4: cannot read NPTS and DT"),
    (["TITLE", "EVENT", "ACCELERATION TIME SERIES IN UNITS OF G", "NPTS= 3.5, DT= .01"],
     "NPTS must be a whole number"),
])
def test_at2_bad_header(tmp_path, lines, match):
    path = write(tmp_path, "bad.AT2", "\n".join(lines) + "\n.1 .2 .3\n")
    with pytest.raises(InputError, match=match) as info:
        read_record(path)
    assert info.value.field == "record" and str(info.value).startswith("record: AT2 header")


def test_at2_bad_dt_values_and_units(tmp_path):
    zero_dt = write(tmp_path, "z.AT2",
                    NEW_HEADER.replace(".0100", "0.0").format(n=3) + ".1 .2 .3\n")
    with pytest.raises(InputError, match=r"^dt: AT2 header line 4: DT must be > 0"):
        read_record(zero_dt)
    nan = write(tmp_path, "n.AT2", NEW_HEADER.format(n=3) + ".1 NaN .3\n")
    with pytest.raises(InputError, match=r"^acceleration: sample 1 is nan"):
        read_record(nan)
    word = write(tmp_path, "w.AT2", NEW_HEADER.format(n=3) + ".1 abc .3\n")
    with pytest.raises(InputError, match=r"^record: AT2 values: cannot read 'abc'"):
        read_record(word)
    ok = write(tmp_path, "ok.AT2", NEW_HEADER.format(n=3) + ".1 .2 .3\n")
    with pytest.raises(InputError, match=r"^units: .*in g"):
        read_record(ok, units="m/s2")
    with pytest.raises(InputError, match=r"^dt: .*disagrees"):
        read_record(ok, dt=0.02)
    assert read_record(ok, dt=0.01).dt == pytest.approx(0.01)


# ----------------------------------------------------------------------------- text
def test_two_column_text(tmp_path):
    text = "# time [s], acc [m/s2]\n\n0.0, 0.0\n0.01, 1.5  # peak\n0.03 -0.5\n0.035,0.25\n"
    rec = read_record(write(tmp_path, "uneven.csv", text), units="m/s2")
    np.testing.assert_allclose(rec.time, [0.0, 0.01, 0.03, 0.035])   # uneven is valid
    np.testing.assert_allclose(rec.acceleration, [0.0, 1.5, -0.5, 0.25])
    assert rec.pga == 1.5 and rec.npts == 4 and rec.duration == pytest.approx(0.035)
    assert rec.dt == pytest.approx(0.01)                               # median step
    np.testing.assert_allclose(read_record(write(tmp_path, "g.txt", text)).acceleration,
                               np.array([0.0, 1.5, -0.5, 0.25]) * G)


def test_one_column_text(tmp_path):
    path = write(tmp_path, "one.txt", "# acceleration in g\n0.0\n0.1\n-0.2\n0.05\n")
    rec = read_record(path, dt=0.02, scale=3.0)
    np.testing.assert_allclose(rec.time, [0.0, 0.02, 0.04, 0.06])
    np.testing.assert_allclose(rec.acceleration, np.array([0.0, 0.1, -0.2, 0.05]) * 3 * G)
    assert rec.pga == pytest.approx(0.6 * G)
    with pytest.raises(InputError, match=r"^dt: a one-column file needs the time step"):
        read_record(path)


@pytest.mark.parametrize("text, field, match", [
    ("0 0\n0.01 abc\n", "record", "line 2: cannot read 'abc'"),
    ("time acc\n0 0\n", "record", "line 1: cannot read 'time'"),
    ("0 0\n0.01 1 2\n", "record", "line 2: expected 2 column"),
    ("0 0 0\n", "record", "expected one or two columns"),
    ("# nothing\n\n", "record", "no data found"),
    ("0 0\n0.01 nan\n", "acceleration", "sample 1 is nan"),
    ("0 0\n0.01 inf\n", "acceleration", "sample 1 is inf"),
    ("0 0\n0.01 1e308\n", "acceleration", "is inf"),             # overflow after *9.81
    ("0 0\n0.02 1\n0.01 2\n", "time", "not strictly increasing at sample 2"),
    ("0 0\n0 1\n", "time", "not strictly increasing"),
    ("0 0\n", "acceleration", "at least two samples"),
])
def test_bad_text_files(tmp_path, text, field, match):
    with pytest.raises(InputError, match=match) as info:
        read_record(write(tmp_path, "bad.txt", text))
    assert info.value.field == field and str(info.value).startswith(f"{field}: ")
    assert "(in bad.txt)" in str(info.value)


def test_bad_arguments_and_files(tmp_path):
    path = write(tmp_path, "ok.txt", "0 0\n0.01 1\n")
    for kwargs, field in [({"units": "cm/s2"}, "units"), ({"scale": -1}, "scale"),
                          ({"scale": math.nan}, "scale"), ({"scale": "x"}, "scale"),
                          ({"dt": 0.0}, "dt"), ({"dt": -0.01}, "dt"), ({"dt": math.inf}, "dt"),
                          ({"dt": 0.5}, "dt")]:                   # disagrees with the file
        with pytest.raises(InputError, match=f"^{field}: "):
            read_record(path, **kwargs)
    with pytest.raises(InputError, match=r"^record: file not found"):
        read_record(tmp_path / "missing.AT2")
    with pytest.raises(InputError, match=r"^record: not a file"):
        read_record(tmp_path)
    assert read_record(path, units="M/S^2").pga == 1.0
    assert read_record(path, scale=0).pga == 0.0


def test_input_error_is_value_error():
    with pytest.raises(ValueError, match="units"):
        read_record("whatever.txt", units="furlongs")
    assert issubclass(InputError, ValueError)


# ----------------------------------------------------------------------------- Record
def test_record_validation_and_conversion():
    rec = Record([0, 1, 3], [1, -2, 0.5], name="x")
    assert rec.time.dtype == np.float64 and rec.acceleration.dtype == np.float64
    assert (rec.dt, rec.duration, rec.pga, rec.npts) == (1.5, 3.0, 2.0, 3)
    with pytest.raises(ValueError):                     # arrays are read-only copies
        rec.acceleration[0] = 5.0
    src = np.array([0.0, 1.0])
    rec2 = Record(np.array([0.0, 0.1]), src)
    src[0] = 9.0
    assert rec2.acceleration[0] == 0.0
    assert "npts=3" in repr(rec)
    cases = [
        (([0, 1], [0, 1, 2]), "time", "has 2 samples but acceleration has 3"),
        (([0], [0]), "acceleration", "at least two samples"),
        (([], []), "acceleration", "at least two samples"),
        (([0, 1], [0, np.nan]), "acceleration", "sample 1 is nan"),
        (([0, np.inf], [0, 1]), "time", "sample 1 is inf"),
        (([0, 1, 1], [0, 1, 2]), "time", "not strictly increasing"),
        (([1, 0], [0, 1]), "time", "not strictly increasing"),
        (([[0, 1]], [[0, 1]]), "time", "1-D"),
        (([0, 1], ["a", "b"]), "acceleration", "array of numbers"),
    ]
    for args, field, match in cases:
        with pytest.raises(InputError, match=f"^{field}: .*{match}"):
            Record(*args)
    with pytest.raises(InputError, match="^name: "):
        Record([0, 1], [0, 1], name=3)


def test_scaled():
    rec = Record([0.0, 0.5], [1.0, -4.0], name="r", event="e", station="s")
    twice = rec.scaled(2)
    np.testing.assert_array_equal(twice.acceleration, [2.0, -8.0])
    assert (twice.name, twice.event, twice.station) == ("r", "e", "s")
    np.testing.assert_array_equal(rec.acceleration, [1.0, -4.0])
    for bad in (-0.5, math.inf, math.nan, None):
        with pytest.raises(InputError, match="^scale: "):
            rec.scaled(bad)


# ----------------------------------------------------------------------------- FEMA P695
def test_suites_sizes_and_names():
    ff, nf = list_records("far-field"), list_records("nearfield")
    assert len(ff) == 44 and len(nf) == 56
    everything = list_records()
    names = [r["name"] for r in everything]
    assert len(everything) == 100 and len(set(names)) == 100
    assert names[0] == "FF01a" and names[43] == "FF22b" and names[-1] == "NF28b"
    assert {r["suite"] for r in ff} == {"far-field"} and {r["suite"] for r in nf} == {"near-field"}
    assert set(everything[0]) == {"name", "suite", "event", "station", "component",
                                  "pga", "dt", "npts"}
    recs = suite_records("near-field")
    assert len(recs) == 56 and len(suite_records("farfield")) == 44
    for info, rec in zip(nf, recs):
        assert info["name"] == rec.name and info["npts"] == rec.npts
        assert rec.pga == pytest.approx(info["pga"] * G)
        assert rec.dt == pytest.approx(info["dt"])
        assert 0.1 < info["pga"] < 1.5
    with pytest.raises(InputError, match=r"^suite: unknown suite 'mid-field'"):
        suite_records("mid-field")
    with pytest.raises(InputError, match=r"^suite: "):
        list_records("xx")


def test_named_defaults():
    elc = get_record("El Centro")
    assert (elc.name, elc.event, elc.station) == ("El Centro", "Imperial Valley-06",
                                                  "El Centro Array #6")
    nor = get_record("northridge")
    assert (nor.event, nor.station) == ("Northridge-01", "Sylmar - Olive View")
    info = {r["name"]: r for r in list_records("near-field")}
    assert info["NF01a"]["component"] == "IMPVALL/H-E06_233"          # fault-normal
    assert info["NF10a"]["component"] == "NORTHR/SYL_032"             # fault-normal
    for rec, short in ((elc, "NF01"), (nor, "NF10")):                # larger-PGA component
        assert info[short + "a"]["pga"] > info[short + "b"]["pga"]
        np.testing.assert_array_equal(rec.acceleration, get_record(short + "a").acceleration)
    print(f"\nEl Centro  PGA = {elc.pga / G:.4f} g = {elc.pga:.3f} m/s2, dt = {elc.dt:g} s, "
          f"npts = {elc.npts}, duration = {elc.duration:g} s")
    print(f"Northridge PGA = {nor.pga / G:.4f} g = {nor.pga:.3f} m/s2, dt = {nor.dt:g} s, "
          f"npts = {nor.npts}, duration = {nor.duration:g} s")
    assert elc.pga / G == pytest.approx(0.442, abs=5e-4) and elc.npts == 7807
    assert nor.pga / G == pytest.approx(0.733, abs=5e-4) and nor.npts == 2000
    assert elc.dt == pytest.approx(0.005) and nor.dt == pytest.approx(0.02)


def test_get_record_and_load(tmp_path):
    a = get_record("nf1A")
    assert a.name == "NF01a" and get_record("FF22b").station == "Tolmezzo"
    assert get_record("ff01a", scale=2).pga == pytest.approx(2 * get_record("FF01a").pga)
    for bad in ("Kobe", "NF29a", "FF01c", "NF00a"):
        with pytest.raises(InputError, match=r"^record: unknown record .*rockflex records"):
            get_record(bad)
    with pytest.raises(InputError, match="^scale: "):
        get_record("El Centro", scale=-2)
    assert load("El-Centro").name == "El Centro"
    path = write(tmp_path, "NF01a", "0 0\n0.01 0.5\n")              # a file wins over a name
    assert load(str(path)).pga == pytest.approx(0.5 * G)
    assert load(path, units="m/s2", scale=2).pga == pytest.approx(1.0)
    with pytest.raises(InputError, match=r"^record: file not found"):
        load(tmp_path / "nope.AT2")
    with pytest.raises(InputError, match=r"^record: unknown record 'nope'"):
        load("nope")
    with pytest.raises(InputError, match=r"^dt: "):
        load("Northridge", dt=0.01)


# ----------------------------------------------------------------------------- pulses
def test_sine_pulse():
    rec = sine_pulse(0.5, 3.0, dt=0.005)
    assert rec.pga == pytest.approx(3.0) and rec.duration == pytest.approx(2.5)
    assert rec.dt == pytest.approx(0.005) and rec.time[0] == 0.0
    t, a = rec.time, rec.acceleration
    assert np.all(a[t > 0.5 + 1e-9] == 0.0)
    np.testing.assert_allclose(a[t <= 0.5], 3.0 * np.sin(2 * np.pi * t[t <= 0.5] / 0.5),
                               atol=1e-12)
    two = sine_pulse(0.4, -1.0, cycles=2.5, dt=0.002, duration=3.0)
    assert two.pga == pytest.approx(1.0) and two.duration == pytest.approx(3.0)
    assert np.all(two.acceleration[two.time > 1.0 + 1e-9] == 0.0)
    assert np.any(two.acceleration[(two.time > 0.9) & (two.time <= 1.0)] != 0.0)


def test_cycloidal_pulses():
    ta = cycloidal_pulse(0.8, 2.0, kind="type-a", dt=0.004)
    tb = cycloidal_pulse(0.8, 2.0, kind="B", dt=0.004)
    for rec in (ta, tb):
        assert rec.pga == pytest.approx(2.0) and rec.duration == pytest.approx(4.0)
        assert np.all(rec.acceleration[rec.time > 0.8 + 1e-9] == 0.0)
    assert tb.acceleration[0] == pytest.approx(2.0) and ta.acceleration[0] == 0.0
    # type-A: residual velocity 0, displacement Vp Tp / 2 with Vp = ap Tp / pi
    dt = ta.dt
    vel_a = np.cumsum(ta.acceleration) * dt
    assert vel_a[-1] == pytest.approx(0.0, abs=1e-9)
    assert np.sum(vel_a) * dt == pytest.approx(2.0 * 0.8 / np.pi * 0.8 / 2, rel=1e-2)
    # type-B: velocity Vp sin(wp t) with Vp = ap Tp / (2 pi)
    inside = tb.time <= 0.8
    vel_b = np.concatenate([[0], np.cumsum((tb.acceleration[1:] + tb.acceleration[:-1]) / 2) * dt])
    np.testing.assert_allclose(vel_b[inside], 2.0 * 0.8 / (2 * np.pi)
                               * np.sin(2 * np.pi * tb.time[inside] / 0.8), atol=2e-3)
    with pytest.raises(InputError, match=r"^kind: "):
        cycloidal_pulse(0.8, 2.0, kind="type-c")


def test_ricker():
    rec = ricker(0.5, 4.0, dt=0.005)
    assert rec.duration == pytest.approx(3.0)
    i = int(np.argmax(np.abs(rec.acceleration)))
    assert rec.acceleration[i] == pytest.approx(4.0) and rec.time[i] == pytest.approx(1.5)
    assert np.all(np.abs(rec.acceleration[np.abs(rec.time - 1.5) > 1.0]) < 1e-12)
    np.testing.assert_allclose(rec.acceleration, rec.acceleration[::-1], atol=1e-12)
    # side lobes at tau = +-sqrt(3/2) Tp / pi reach -2 exp(-3/2) A
    assert rec.acceleration.min() == pytest.approx(-2 * np.exp(-1.5) * 4.0, rel=1e-3)


@pytest.mark.parametrize("make", [sine_pulse, cycloidal_pulse, ricker])
@pytest.mark.parametrize("kwargs, field", [
    ({"period": 0.0}, "period"), ({"period": -1.0}, "period"), ({"period": math.nan}, "period"),
    ({"amplitude": math.inf}, "amplitude"), ({"amplitude": "big"}, "amplitude"),
    ({"dt": 0.0}, "dt"), ({"dt": -0.01}, "dt"), ({"dt": 0.2}, "dt"),
    ({"duration": 0.1}, "duration"), ({"duration": -1.0}, "duration"),
])
def test_pulse_validation(make, kwargs, field):
    args = {"period": 0.5, "amplitude": 1.0, **kwargs}
    period, amplitude = args.pop("period"), args.pop("amplitude")
    with pytest.raises(InputError, match=f"^{field}: "):
        make(period, amplitude, **args)


def test_sine_cycles_validation():
    with pytest.raises(InputError, match="^cycles: "):
        sine_pulse(0.5, 1.0, cycles=0)
