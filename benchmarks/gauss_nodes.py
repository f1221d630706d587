"""How exact the Gauss–Legendre nodes of a substep's damping work are, in 50 digits (a script,
not a test; needs mpmath, which rockflex does not depend on: ``pip install mpmath``).

For the response to a ramp over a turn z = λτ, ``p(s) = Re 2(e^{zs} − 1 − zs)/z²`` (the term of a
substep whose Taylor coefficients fall off slowest), prints the relative error of n nodes on
``∫₀¹ p² ds`` beside ``rockflex.engine.energy.ramp_gauss_error``'s estimate, at the bounds that
:func:`~rockflex.engine.energy.taylor_work` uses (8 nodes up to TAYLOR_ANGLE, 6 up to
SIX_NODE_ANGLE) and at z = 1, for real z and complex z of several phases.
"""
from __future__ import annotations

import math

import mpmath as mp

from rockflex.engine.energy import SIX_NODE_ANGLE, TAYLOR_ANGLE, ramp_gauss_error

mp.mp.dps = 50


def gauss_rule(n):
    """n Gauss–Legendre nodes and weights on (0, 1), in mpmath's precision."""
    nodes = sorted(mp.re(r) for r in mp.polyroots(mp.taylor(lambda x: mp.legendre(n, x), 0, n)[::-1],
                                                   maxsteps=200, extraprec=200))
    weights = [1 / ((1 - x * x) * mp.diff(lambda t: mp.legendre(n, t), x) ** 2) for x in nodes]
    return [(1 + x) / 2 for x in nodes], weights


def relative_error(rule, z):
    xs, ws = rule

    def p2(s):
        return mp.re(2 * (mp.exp(z * s) - 1 - z * s) / z ** 2) ** 2

    exact = mp.quad(p2, [0, 1])
    return abs(sum(w * p2(x) for x, w in zip(xs, ws)) - exact) / exact


def main():
    rules = {n: gauss_rule(n) for n in (4, 5, 6, 8)}
    cases = [(8, 0.5 * TAYLOR_ANGLE), (6, 0.5 * SIX_NODE_ANGLE), (5, 0.0376), (4, 0.04),
             (6, 1.0), (5, 1.0), (4, 1.0)]
    print(f"{'nodes':>5} {'z':>7} {'estimate':>9}  error at phases 0, 0.5, 1.2, pi/2, 2.5, 3.1")
    for n, z in cases:
        errors = [float(relative_error(rules[n], mp.mpf(z) * mp.expj(phase)))
                  for phase in (0.0, 0.5, 1.2, math.pi / 2, 2.5, 3.1)]
        print(f"{n:>5} {z:>7.4f} {ramp_gauss_error(n, z):>9.2e}  " + " ".join(f"{e:.2e}" for e in errors))


if __name__ == "__main__":
    main()
