"""The numerics: the one event-driven integrator (a numba kernel) that advances a
:class:`~rockflex.model.hybrid.HybridSystem` exactly between events and locates guards.

Imports ``model`` and the core only.
"""
