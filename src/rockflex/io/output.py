"""Writing results: time series to CSV / NPZ / NetCDF, figures, JSON-ready summaries.

Files are written to a temporary name beside the target and renamed when complete, so
that a failed run never leaves a half-written file behind.
"""
from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError

if TYPE_CHECKING:                      # annotations only: the uplifted modes need scipy.optimize
    from ..model.uplifted import UpliftedModes
    from ..simulate import Response

SERIES_FORMATS = (".csv", ".npz", ".nc")


@contextlib.contextmanager
def atomic_path(path, suffix: str | None = None):
    """Yield a temporary path in the target's folder; rename it to ``path`` on success."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise InputError("out", f"folder does not exist: {folder}")
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.", suffix=suffix or path.suffix)
    os.close(fd)
    try:
        yield Path(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)            # mkstemp makes it private; files are not
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


@contextlib.contextmanager
def staged_folder(out_dir):
    """Yield ``(work, names)``: a temporary folder beside ``out_dir`` to write a command's
    files into, and the list of the file names to keep. When the block ends without error
    those files are moved into ``out_dir`` (created if missing; files of an earlier run
    there are replaced), so a failed or killed run never leaves half its outputs; the
    temporary folder is removed either way. InputError (field ``out``) if ``out_dir`` is a
    file or its parent cannot be made."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("out", f"not a folder: {out}")
    parent = out.parent if str(out.parent) else Path(".")
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError("out", f"cannot create {parent}: {exc.strerror}") from None
    work = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".partial", dir=parent))
    names: list[str] = []
    try:
        yield work, names
        out.mkdir(exist_ok=True)
        for name in names:
            os.replace(work / name, out / name)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def check_series_path(path) -> Path:
    path = Path(path)
    if path.suffix.lower() not in SERIES_FORMATS:
        raise InputError("out", f"unknown format {path.suffix!r} (use {', '.join(SERIES_FORMATS)})")
    if not (path.parent if str(path.parent) else Path(".")).is_dir():
        raise InputError("out", f"folder does not exist: {path.parent}")
    return path


def check_plot_path(path) -> Path:
    path = Path(path)
    if path.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise InputError("plot", f"unknown format {path.suffix!r} (use .png, .pdf or .svg)")
    if not (path.parent if str(path.parent) else Path(".")).is_dir():
        raise InputError("plot", f"folder does not exist: {path.parent}")
    return path


def series_columns(resp: "Response") -> dict[str, np.ndarray]:
    """The time series of a response as named columns (SI units)."""
    cols = {"time": resp.time, "ground_acceleration": resp.ground_acceleration, "pivot": resp.pivot,
            "theta": resp.theta, "theta_dot": resp.theta_dot, "roof_displacement": resp.roof_displacement,
            "base_shear": resp.base_shear, "overturning_moment": resp.overturning_moment,
            "pivot_reaction": resp.pivot_reaction}
    for n in range(resp.modes):
        cols[f"D{n + 1}"] = resp.D[:, n]
        cols[f"q{n + 1}"] = resp.q[:, n]
        cols[f"base_shear_mode{n + 1}"] = resp.modal_base_shears[:, n]
    u = resp.story_displacements
    for i in range(u.shape[1]):
        cols[f"u{i + 1}"] = u[:, i]
    return cols


FOOTER_KEYS = ("overturning", "overturned", "overturning_decided_by", "tail_duration", "lifted_off",
               "lift_off_time", "pivot_reaction_min")
"""Summary keys a CSV series carries in its last line (``# key=value ...``, a comment to CSV readers)."""


def series_footer(resp: "Response") -> str:
    """The CSV's last line: the rule that decided overturning and the run's flags."""
    doc = resp.summary()
    return "# " + " ".join(f"{k}={_attr(doc[k])}" for k in FOOTER_KEYS if k in doc)


def write_series(resp: "Response", path) -> Path:
    """Write the time series of ``resp`` to ``path`` (.csv, .npz or .nc)."""
    path = check_series_path(path)
    cols = series_columns(resp)
    with atomic_path(path) as tmp:
        suffix = path.suffix.lower()
        if suffix == ".csv":
            header = ",".join(cols)
            np.savetxt(tmp, np.column_stack(list(cols.values())), delimiter=",", header=header,
                       comments="", fmt="%.10e", footer=series_footer(resp))
        elif suffix == ".npz":
            with open(tmp, "wb") as fh:
                np.savez_compressed(fh, **cols)
        else:
            import xarray as xr
            ds = xr.Dataset({k: ("time", v) for k, v in cols.items() if k != "time"},
                            coords={"time": cols["time"]},
                            attrs={k: _attr(v) for k, v in resp.summary().items()})
            ds.to_netcdf(tmp)
    return path


def _attr(v):
    if v is None:
        return "none"
    if isinstance(v, bool):
        return int(v)
    if isinstance(v, list):
        return "; ".join(map(str, v))
    return v


def modes_summary(system, up: UpliftedModes) -> dict:
    """The ``rockflex modes --json`` document (DESIGN.md §3 keys)."""
    rock = {"p2": system.p2, "overturning_angle": system.overturning_angle,
            "resisting_moment": system.resisting_moment, "inertia": system.inertia,
            "rocking_eigenvalue": up.rocking_eigenvalue, "aspect_ratio": system.aspect_ratio,
            "critical_base_shear": system.critical_base_shear}
    if system.kind == "podium":
        rock.update(restitution=system.restitution, alpha=system.alpha, M_theta=system.M_theta,
                    gamma=_finite(system.gamma), eta=_finite(system.eta), half_width=system.column_half_width,
                    half_height=system.column_half_height)
    else:
        rock.update(total_mass=system.total_mass, L0=system.L0, half_width=system.half_width)
    md = system.building.modes
    return {
        "system": {"base": system.kind, "building": system.building.kind, "stories": system.building.stories,
                   "damping": system.building.damping,
                   **({} if system.gravity == "none" else {"gravity": system.gravity})},
        "fixed": {"frequencies": md.frequencies.tolist(), "periods": md.periods.tolist(),
                  "effective_mass": md.effective_mass.tolist(),
                  "effective_height": md.effective_height.tolist()},
        "uplifted": {"frequencies": up.frequencies.tolist(), "periods": (2 * np.pi / up.frequencies).tolist(),
                     "ratios": up.ratios.tolist(), "eigen_frequencies": up.eigen_frequencies.tolist(),
                     "max_relative_difference": up.max_relative_difference},
        "rocking": rock,
    }


def _finite(x):
    return float(x) if np.isfinite(x) else None


def dumps(doc) -> str:
    return json.dumps(doc, indent=2, default=_json_default, allow_nan=False)


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o).__name__)
