"""Physical constants shared by every layer (SI units)."""
from __future__ import annotations

__all__ = ["G"]

G = 9.81
"""Standard gravity [m/s²]: converts records in g to m/s², and weights to forces."""
