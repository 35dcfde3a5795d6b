"""ParaView-readable output of a trial's snapshots with pyevtk (VTK XML, not hand-formatted text).

Each snapshot gives ``fluid_<step>.vti`` (image data, one cell per lattice node: velocity, solid
fraction, wall mask) and ``particles_<step>.vtu`` (one point per particle: radius, velocity;
none while the channel holds no particle). Lengths
are in metres, times in seconds; VTK XML has no unit attribute, so each array's unit is in its
name (``velocity [m/s]``). ``trial.pvd`` indexes the files by time (part 0 the fluid, part 1 the
particles), so ParaView opens the trial as one animation of two blocks. (No per-file TIME field
data: pyevtk writes FieldData inside the Piece, where VTK's readers do not look.)
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from pyevtk.hl import imageToVTK, pointsToVTK
from pyevtk.vtk import VtkGroup

#: (name in the files, the snapshot's key) of the fluid cell arrays and the particle point arrays
FLUID_ARRAYS = {"velocity [m/s]": "u", "solid_fraction [1]": "solid_fraction", "wall [1]": "solid"}
PARTICLE_ARRAYS = {"radius [m]": "radius", "velocity [m/s]": "velocity"}
PARTS = {"fluid": 0, "particles": 1}


def _c(a) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(a, dtype=float))


def _components(a):
    """A scalar array as it is; a vector as pyevtk's tuple of components: the fluid's velocity
    is (3, nx, ny, nz), the particles' (n, 3)."""
    a = np.asarray(a, dtype=float)
    if a.ndim == 4:
        return tuple(_c(a[i]) for i in range(3))
    if a.ndim == 2:
        return tuple(_c(a[:, i]) for i in range(3))
    return _c(a)


class VTKWriter:
    """Callable for ``solver.run_trial(..., snapshot=(every, writer))``."""

    def __init__(self, out_dir: str | Path):
        self.out = Path(out_dir)
        self.out.mkdir(parents=True, exist_ok=True)
        self.entries: list[tuple[str, float, str]] = []

    def __call__(self, snap: dict) -> None:
        step, t = int(snap["step"]), float(snap["t"])
        p = snap["particles"]
        pos = _c(p["position"]).reshape(-1, 3)
        if len(pos):   # pyevtk writes no empty point set: a step with no particle has no part 1
            base = str(self.out / f"particles_{step:08d}")
            pointsToVTK(base, *(_c(pos[:, i]) for i in range(3)),
                        data={name: _components(p[key]) for name, key in PARTICLE_ARRAYS.items()})
            self.entries.append((base + ".vtu", t, "particles"))
        f = snap["fluid"]
        dx = float(snap["dx_si"])
        base = str(self.out / f"fluid_{step:08d}")
        # origin_si is the centre of node (0, 0, 0); a cell is a node's volume, so the image
        # starts half a node lower (the lower recessed wall plane is then at a cell face)
        origin = tuple(float(o) - 0.5 * dx for o in snap["origin_si"])
        imageToVTK(base, origin=origin, spacing=(dx, dx, dx),
                   cellData={name: _components(f[key]) for name, key in FLUID_ARRAYS.items()})
        self.entries.append((base + ".vti", t, "fluid"))

    def close(self) -> Path:
        group = VtkGroup(str(self.out / "trial"))
        for path, t, name in self.entries:
            # pyevtk stores the path relative to the .pvd
            group.addFile(filepath=path, sim_time=t, part=str(PARTS[name]), name=name)
        group.save()
        return self.out / "trial.pvd"
