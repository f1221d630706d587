"""Every number rockflex prints stays the same: the ``--json`` of ``modes`` and
``simulate`` for every preset and example, a small spectrum dataset and ``paper
--quick``'s results.json, compared bit for bit with ``tests/regression/snapshot.json``
(see ``tests/regression/snapshot.py`` for what it holds and how to rewrite it)."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "regression"))
import snapshot  # noqa: E402

STORED = json.loads(snapshot.SNAPSHOT.read_text())


def _same(stored, current, where=""):
    """Exact equality (NaN equal to NaN), naming the first place that differs."""
    assert json.dumps(current, sort_keys=True) == json.dumps(stored, sort_keys=True), where


@pytest.mark.parametrize("key", sorted(STORED["cli"]))
def test_cli_json_unchanged(key, cli_now):
    _same(STORED["cli"][key], cli_now[key], key)


def test_the_same_commands_are_covered(cli_now):
    assert sorted(cli_now) == sorted(STORED["cli"])


def test_spectrum_dataset_unchanged():
    _same(STORED["spectrum"], snapshot.spectrum_output())


def test_paper_quick_results_unchanged():
    now = snapshot.paper_output()
    for section in STORED["paper"]["sections"]:
        _same(STORED["paper"]["sections"][section], now["sections"][section], section)
    _same(STORED["paper"], now)


@pytest.fixture(scope="module")
def cli_now():
    return snapshot.cli_outputs()
