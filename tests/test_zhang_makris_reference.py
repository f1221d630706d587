"""The independent Zhang & Makris (2001) block (tests/zhang_makris.py) against their closed
form: under a one-sine pulse the least amplitude that overturns the block without an impact
is their eq. 47 (J. Eng. Mech. 127(5); restated in shared/paper/references.md). This pins
the reference that the linear overturning rule will be tested against, and records what
the published linear theory says: the block passes θ = α during the pulse and survives."""
import math

import numpy as np
import pytest

from zhang_makris import G, overturning_without_impact_amplitude, rock

P, ALPHA, R = 2.0, 0.2, 0.9


def _sine(ratio, amplitude_ratio, dt=0.002):
    wp = ratio * P
    tp = 2 * math.pi / wp
    t = np.arange(0.0, 3 * tp + dt / 2, dt)
    a = np.where(t <= tp, amplitude_ratio * G * ALPHA * np.sin(wp * t), 0.0)
    return t, a


@pytest.mark.parametrize("ratio", [1.5, 3.0, 6.0])
def test_eq47_separates_survival_from_overturning_without_impact(ratio):
    a47 = overturning_without_impact_amplitude(ratio)
    over, impacts, peak = rock(P, ALPHA, R, *_sine(ratio, 1.01 * a47))
    assert over and impacts == 0
    over, impacts, peak = rock(P, ALPHA, R, *_sine(ratio, 0.99 * a47))
    assert not (over and impacts == 0)
    # below the boundary the block went past θ = α during the pulse and came back:
    # a first-|θ| = α rule would have called it overturned
    assert peak > 1.0


def test_eq47_closed_form_limits():
    """Long pulses (ω_p/p → 0): the exponential of eq. 47 vanishes, tan ψ = p/ω_p and
    a_p/(g α) = √(1 + (ω_p/p)²) → 1, the uplift level itself; the printed phase equation
    holds at the returned amplitude."""
    for ratio in (0.05, 0.1):
        expected = math.sqrt(1 + ratio**2)
        assert overturning_without_impact_amplitude(ratio) == pytest.approx(expected, rel=1e-12)
    for ratio in (1.0, 4.0, 10.0):
        psi = math.asin(1.0 / overturning_without_impact_amplitude(ratio))
        lhs = ratio * math.sin(psi) - math.cos(psi)
        assert lhs == pytest.approx(-math.exp(-(2 * math.pi - psi) / ratio), abs=1e-12)
