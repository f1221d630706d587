"""Every number rockflex prints stays the same: the ``--json`` of ``modes`` and
``simulate`` for every preset and example, a small spectrum dataset and ``paper
--quick``'s results.json, compared bit for bit with ``tests/regression/snapshot.json`` on
a machine like the one that wrote it, to 1e-7 on another (see
``tests/regression/snapshot.py`` for what it holds, why, and how to rewrite it)."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "regression"))
import snapshot  # noqa: E402

STORED = json.loads(snapshot.SNAPSHOT.read_text())
SAME_MACHINE = STORED.get("machine") == snapshot.machine()


def _same(stored, current, where=""):
    """Bit for bit on the snapshot's machine (NaN equal to NaN), else to MACHINE_RTOL;
    naming the first places that differ."""
    found = snapshot.differences(stored, current, where, 0.0 if SAME_MACHINE else snapshot.MACHINE_RTOL)
    assert not found, "\n".join(found[:5]) + (f"\n… {len(found)} in all" if len(found) > 5 else "")


def test_differences_can_fail():
    """The comparison of both kinds finds a change in the last bit, a count, a flag and a
    structure, and the tolerant one lets a change within MACHINE_RTOL through."""
    base = {"theta_max": 0.1, "impacts": 3, "overturned": False, "energy_balance_error": 1e-12,
            "peaks": [1.0]}
    bumped = dict(base, theta_max=0.1 + 2 ** -55)
    assert snapshot.differences(base, bumped)
    assert not snapshot.differences(base, bumped, rtol=snapshot.MACHINE_RTOL)
    assert snapshot.differences(base, dict(base, theta_max=0.1 * (1 + 1e-6)), rtol=snapshot.MACHINE_RTOL)
    for change in ({"impacts": 4}, {"overturned": True}, {"peaks": [1.0, 2.0]},
                   {"energy_balance_error": 1e-9}):
        assert snapshot.differences(base, dict(base, **change), rtol=snapshot.MACHINE_RTOL), change
    assert not snapshot.differences(base, dict(base, energy_balance_error=3e-12), rtol=snapshot.MACHINE_RTOL)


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
