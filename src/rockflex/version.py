"""The installed package's version, read from its metadata (one source: pyproject.toml)."""
from __future__ import annotations

from importlib import metadata

__all__ = ["__version__"]

try:
    __version__ = metadata.version("rockflex")
except metadata.PackageNotFoundError:   # pragma: no cover - a source tree that was never installed
    __version__ = "0+unknown"
