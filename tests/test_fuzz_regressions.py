"""Inputs the fuzzer (fuzz/fuzz_inputs.py) found; each must parse or raise InputError, fast."""
import json
import time
import tomllib
from pathlib import Path

import pytest

import rockflex as rf
from rockflex.io.systems import system_from_dict

DATA = Path(__file__).parent / "data" / "fuzz"


def test_glued_digit_run_in_an_at2_file_is_rejected_quickly():
    # a 60-digit run made the glued-field regular expression backtrack for ~35 s
    t = time.process_time()
    with pytest.raises(rf.InputError, match="record"):
        rf.read_record(DATA / "slow-glued-digits.AT2")
    assert time.process_time() - t < 5.0


def test_huge_integer_in_a_system_file():
    text = (DATA / "huge-integer-height.json").read_text()
    docs = []
    for parse in (json.loads, tomllib.loads):
        try:
            docs.append(parse(text))
        except (ValueError, tomllib.TOMLDecodeError):
            pass
    doc = {"building": {"kind": "custom", "mass": [1e5, 2e5], "stiffness": [[2e8, -1e8], [-1e8, 1e8]],
                        "heights": [10**400, 6]}, "base": {"kind": "foundation", "aspect_ratio": 3}}
    for d in docs + [doc]:
        with pytest.raises(rf.InputError):
            system_from_dict(d)


def test_huge_story_count_is_refused():
    doc = tomllib.loads((DATA / "huge-story-count.toml").read_text())
    with pytest.raises(rf.InputError, match="building.stories"):
        system_from_dict(doc)
