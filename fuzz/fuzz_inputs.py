"""Fuzz the record readers and the system-file loader with atheris.

Every input must either parse or raise rockflex's own InputError; anything else is a
crash, which atheris reports with the input that caused it (saved as crash-*).

    pip install atheris
    python fuzz/fuzz_inputs.py at2    -max_total_time=120 fuzz/corpus/at2
    python fuzz/fuzz_inputs.py text   -max_total_time=120 fuzz/corpus/text
    python fuzz/fuzz_inputs.py system -max_total_time=120 fuzz/corpus/system

(the corpus folders hold the seeds and collect what the fuzzer finds; copy them first if
the seeds should stay untouched)
"""
import json
import os
import sys
import tempfile
import tomllib

import atheris

# third-party libraries first, so that only rockflex's own code is instrumented
import numba  # noqa: F401
import numpy  # noqa: F401
import rich  # noqa: F401
import scipy.linalg  # noqa: F401
import scipy.optimize  # noqa: F401
import scipy.signal  # noqa: F401
import xarray  # noqa: F401

with atheris.instrument_imports(include=["rockflex"]):
    import rockflex as rf
    from rockflex.io.systems import system_from_dict

TMP = tempfile.mkdtemp(prefix="rockflex-fuzz-")
AT2_SEED = (b"PEER NGA STRONG MOTION DATABASE RECORD\nIMPERIAL VALLEY 10/15/79, EL CENTRO ARRAY #6, 233\n"
            b"ACCELERATION TIME SERIES IN UNITS OF G\nNPTS=    6, DT=   .0100 SEC\n"
            b"  .1E-01 -.2E-01  .3E-01\n .0 .1 -.2\n")


def _read(data: bytes, suffix: str, **kw):
    path = os.path.join(TMP, "rec" + suffix)
    with open(path, "wb") as fh:
        fh.write(data)
    try:
        rf.read_record(path, **kw)
    except rf.InputError:
        pass


def fuzz_at2(data: bytes):
    _read(data, ".AT2")


def fuzz_text(data: bytes):
    fdp = atheris.FuzzedDataProvider(data)
    dt = fdp.PickValueInList([None, 0.01, -1.0, 0.0, float("nan")])
    _read(fdp.ConsumeBytes(fdp.remaining_bytes()), ".txt", dt=dt)


def fuzz_system(data: bytes):
    text = data.decode("utf-8", "replace")
    docs = []
    for parse in (json.loads, tomllib.loads):
        try:
            docs.append(parse(text))
        except (ValueError, tomllib.TOMLDecodeError, RecursionError):
            pass                               # not a document: the loader's file errors cover it
    for doc in docs:
        try:
            system_from_dict(doc)
        except rf.InputError:
            pass


TARGETS = {"at2": fuzz_at2, "text": fuzz_text, "system": fuzz_system}

if __name__ == "__main__":
    target = TARGETS[sys.argv[1]]
    atheris.Setup([sys.argv[0]] + sys.argv[2:], target)
    atheris.Fuzz()
