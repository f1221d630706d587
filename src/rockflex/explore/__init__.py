"""``rockflex explore``: a local web page where a user picks a building, a base, a record
and a scale and sees the full model and the 2DOF respond at once (docs/explore.md).

:mod:`.compute` turns the page's choices (a system document, a record name, a scale) into
the numbers the page draws; :mod:`.server` serves the page and that computation over HTTP
on 127.0.0.1 with the standard library alone.
"""
from .compute import DEFAULTS, MAP_GRID, evaluate, record_choices
from .server import make_server, serve

__all__ = ["DEFAULTS", "MAP_GRID", "evaluate", "record_choices", "make_server", "serve"]
