"""A trial's particles over time, as one small netCDF file (xarray), for figures of the deposit.

``clog trial --particles FILE`` writes it: every snapshot's particles (position, velocity, radius;
SI, float32, padded with NaN to the most particles any snapshot held), the snapshot's step, t,
D̄ and exit count, and the cell a figure needs (its extent, the ridges' boxes and the clog
criterion's stationary speed). The VTK output (:mod:`clogcampaign.vtk`) is the same snapshots with
the fluid, for ParaView; this file is what ``analysis.snapshots`` draws, a few MB for a trial where
the VTK is GB. :class:`AtD` passes on only the first snapshot at or after each chosen D̄, so the VTK
of a few moments (the exit rate's dips, read off a finished trial's record) costs a few files.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

#: format tag of the file (attrs["format"]); analysis.snapshots refuses another
FORMAT = "clogcampaign-particle-series-1"


class AtD:
    """Forward to ``fn`` only the first snapshot at or after each D̄ of ``at`` (ascending)."""

    def __init__(self, fn, at):
        self.fn = fn
        self.pending = sorted(float(x) for x in at)

    def __call__(self, snap: dict) -> None:
        if self.pending and float(snap["D"]) >= self.pending[0]:
            while self.pending and float(snap["D"]) >= self.pending[0]:
                self.pending.pop(0)
            self.fn(snap)


class Tee:
    """One snapshot callable that calls several."""

    def __init__(self, *fns):
        self.fns = [f for f in fns if f is not None]

    def __call__(self, snap: dict) -> None:
        for f in self.fns:
            f(snap)


class ParticleSeries:
    """Callable for ``solver.run_trial(..., snapshot=(every, writer))``; :meth:`close` writes
    the file with ``attrs`` (provenance: campaign, point, trial, seed, command) added."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.rows: list[dict] = []
        self.cell: dict | None = None

    def __call__(self, snap: dict) -> None:
        p = snap["particles"]
        self.cell = snap["cell_si"]
        self.rows.append({"step": int(snap["step"]), "t": float(snap["t"]), "D": float(snap["D"]),
                          "exits": int(snap["exits"]),
                          "position": np.asarray(p["position"], np.float32).reshape(-1, 3),
                          "velocity": np.asarray(p["velocity"], np.float32).reshape(-1, 3),
                          "radius": np.asarray(p["radius"], np.float32).reshape(-1)})

    def dataset(self, attrs: dict | None = None) -> xr.Dataset:
        if not self.rows:
            raise ValueError("no snapshot was taken (the trial ended before the first)")
        n_s, n_p = len(self.rows), max(1, max(len(r["radius"]) for r in self.rows))
        pos = np.full((n_s, n_p, 3), np.nan, np.float32)
        vel = np.full((n_s, n_p, 3), np.nan, np.float32)
        rad = np.full((n_s, n_p), np.nan, np.float32)
        for i, r in enumerate(self.rows):
            k = len(r["radius"])
            pos[i, :k], vel[i, :k], rad[i, :k] = r["position"], r["velocity"], r["radius"]
        col = {k: ("snapshot", np.array([r[k] for r in self.rows])) for k in ("step", "t", "D", "exits")}
        c = self.cell
        ds = xr.Dataset(
            {"position": (("snapshot", "particle", "xyz"), pos, {"units": "m"}),
             "velocity": (("snapshot", "particle", "xyz"), vel, {"units": "m/s"}),
             "radius": (("snapshot", "particle"), rad, {"units": "m"}),
             "ridge_box": (("ridge", "bound"), np.asarray(c["ridge_boxes"], float).reshape(-1, 6),
                           {"units": "m", "bounds": "xlo xhi ylo yhi zlo zhi"}),
             **col},
            coords={"xyz": ["x", "y", "z"]},
            attrs={"format": FORMAT, "d": float(c["d"]), "x_hi": float(c["x_hi"]), "h": float(c["h"]),
                   "l": float(c["l"]), "v_stationary": float(c["v_stationary"]),
                   "frame": "x wall-normal from the lower recessed plane to x_hi, y spanwise "
                            "(periodic over h), z streamwise (periodic over l); SI units"})
        ds["t"].attrs["units"] = "s"
        for k, v in (attrs or {}).items():
            ds.attrs[k] = v if isinstance(v, (int, float, str)) else str(v)
        return ds

    def close(self, attrs: dict | None = None) -> Path:
        from .collect import write_dataset
        ds = self.dataset(attrs)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        write_dataset(ds, self.path)
        return self.path
