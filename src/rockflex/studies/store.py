"""The chunk store: each finished chunk of a plan as one NetCDF file in a folder, written
atomically (a temporary name, then renamed: a killed run never leaves half a chunk) and
tagged with the plan's identity, so that a rerun reads the finished chunks and computes
only the missing ones."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.output import atomic_path
from ..version import __version__
from .plan import Plan
from .tasks import fields

__all__ = ["ChunkStore", "write_netcdf"]


class ChunkStore:
    """The chunk files ``chunk-NNNNN.nc`` of one plan in ``folder`` (created if missing;
    temporaries of a killed run are removed)."""

    def __init__(self, folder, plan: Plan):
        self.folder = Path(folder)
        self.plan = plan
        self.folder.mkdir(parents=True, exist_ok=True)
        for stale in self.folder.glob(".chunk-*"):
            stale.unlink(missing_ok=True)

    def path(self, cid: int) -> Path:
        return self.folder / f"chunk-{cid:05d}.nc"

    def finished(self) -> dict[int, dict]:
        """The finished chunks, {chunk: data}. Unreadable or incomplete files are left to be
        computed again; InputError (field ``out``) if the folder holds another sweep's chunks."""
        results = {}
        for cid in range(self.plan.n_chunks):
            if self.path(cid).exists():
                data = self.read(cid)
                if data is not None:
                    results[cid] = data
        for path in self.folder.glob("chunk-*.nc"):       # chunks beyond this plan
            m = re.fullmatch(r"chunk-(\d+)\.nc", path.name)
            if m and int(m.group(1)) >= self.plan.n_chunks:
                self._open(path)
        return results

    def read(self, cid: int) -> dict | None:
        """A finished chunk's data, None if the file is unreadable or incomplete."""
        ds = self._open(self.path(cid))
        if ds is None:
            return None
        want = fields(self.plan)
        if ds.sizes.get("index") != self.plan.chunk_units(cid) or any(k not in ds for k in want):
            return None
        return {k: ds[k].values.astype(dt) for k, dt in want.items()}

    def write(self, cid: int, data: dict):
        """Write chunk ``cid``: a NetCDF3 file (one variable per field on dim ``index``,
        booleans as int8 with ``dtype = "bool"`` as xarray writes them), written by scipy's
        netcdf_file directly: ~2 ms a chunk, where building an xarray Dataset and encoding
        it took ~13 ms (a chunk of 352 2DOF analyses computes in ~90 ms)."""
        from scipy.io import netcdf_file
        plan = self.plan
        start, stop = plan.chunk_range(cid)
        with atomic_path(self.path(cid)) as tmp:
            f = netcdf_file(tmp, "w", version=2)
            try:
                for key, value in {"sweep_id": plan.sweep_id, "kind": plan.kind, "chunk": cid, "start": start,
                                   "stop": stop, "rockflex_version": __version__}.items():
                    setattr(f, key, value)
                f.createDimension("index", stop - start)
                f.createVariable("index", "i4", ("index",))[:] = np.arange(start, stop, dtype=np.int32)
                for key, value in data.items():
                    value = np.asarray(value)
                    if value.dtype == np.bool_:
                        var = f.createVariable(key, "i1", ("index",))
                        var[:] = value.astype(np.int8)
                        var.dtype = "bool"
                    else:
                        f.createVariable(key, value.dtype.newbyteorder(">").str, ("index",))[:] = value
            finally:
                f.close()

    def _open(self, path: Path):
        """The loaded dataset of a chunk file of this sweep, None if unreadable."""
        import xarray as xr
        try:
            with xr.open_dataset(path, engine="scipy") as ds:
                ds.load()
        except Exception:                       # unreadable: compute it again
            return None
        if ds.attrs.get("sweep_id") != self.plan.sweep_id:
            raise InputError("out", f"{path.parent} holds chunks of another sweep ({path.name}: sweep "
                             f"{ds.attrs.get('sweep_id')}, this one is {self.plan.sweep_id}); remove them or "
                             f"choose another folder")
        return ds


def write_netcdf(ds, path) -> Path:
    """Write a dataset to ``path`` atomically (NetCDF, xarray's default engine)."""
    path = Path(path)
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp)
    return path
