"""Inputs the property-based tests (tests/test_properties.py) found; see docs/robustness.md."""

import rockflex as rf


def _chattering_podium():
    """A 30-story shear building (T_1 = 4.6 s, ζ = 10.5 %) on three slender columns
    (H/B = 30, r = 0.9978) under 1.84 s of NF05b (a window the dedicated run drew)."""
    b = rf.uniform_building("shear", 30, 4.595966941445445, damping=0.1052097893332929)
    H = 1.7724279650851145
    cap = 20527.574614977693
    s = rf.Podium(b, 3, H, H / 30.0, cap / (3 * 15.796309472694944), cap)
    src = rf.get_record("NF05b")
    n = 369                                          # 1.84 s at dt = 0.005 s
    rec = rf.Record(src.time[:n] - src.time[0], src.acceleration[3606:3606 + n] * 3.0774830776733815)
    return s, rec


def test_podium_impact_chatter_returns_to_rest():
    """It chattered: from t ≈ 1.83 s the superstructure kept |θ̇| after each impact near
    3.4e-7 rad/s (6× rest_velocity) while pushing θ straight back (impacts every
    35–190 ns, rebounds ~1e-14 rad, below the resolution of θ): millions of impacts. The
    Zeno sequence now also ends when the rebound would rise less than 1e-12 θ_ov."""
    s, rec = _chattering_podium()
    r = rf.simulate(s, rec, model="full", series=False, energy=False)
    assert r.uplifts == 1 and not r.overturned
    # θ̇ ≈ 2.2e-4 rad/s after the 215th impact at 1.80 s; a geometric Zeno sequence
    # (ratio r) reaches the rest threshold 5.5e-8 rad/s within ≈ 3,800 more impacts
    assert r.impacts < 10_000
