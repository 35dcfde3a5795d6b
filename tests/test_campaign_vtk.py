"""The VTK output is read back by VTK's own readers (the `vtk` package): the arrays, their names
and units, the particle radii, the index order of the fluid grid, and the .pvd time series that
ParaView opens as one animation."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from campaign_helpers import TINY_LBM, run_clog, write_campaign
from clogcampaign.vtk import FLUID_ARRAYS, PARTICLE_ARRAYS, PARTS, VTKWriter

vtk = pytest.importorskip("vtk")
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402


def _read(path: Path):
    reader = (vtk.vtkXMLImageDataReader() if path.suffix == ".vti"
              else vtk.vtkXMLUnstructuredGridReader())
    reader.SetFileName(str(path))
    reader.Update()
    assert reader.GetErrorCode() == 0, path
    return reader.GetOutput()


def _arrays(data) -> dict:
    return {data.GetArrayName(i): vtk_to_numpy(data.GetArray(i)) for i in range(data.GetNumberOfArrays())}


def _series(pvd: Path) -> list[tuple[float, int, str]]:
    """(timestep, part, file) of each DataSet of a .pvd, parsed by VTK's XML parser."""
    parser = vtk.vtkXMLDataParser()
    parser.SetFileName(str(pvd))
    assert parser.Parse() == 1
    root = parser.GetRootElement()
    assert root.GetName() == "VTKFile" and root.GetAttribute("type") == "Collection"
    coll = root.GetNestedElement(0)
    assert coll.GetName() == "Collection"
    out = []
    for i in range(coll.GetNumberOfNestedElements()):
        e = coll.GetNestedElement(i)
        out.append((float(e.GetAttribute("timestep")), int(e.GetAttribute("part")), e.GetAttribute("file")))
    return out


def _check_series(pvd: Path) -> list[float]:
    """Every time step has one fluid file (part 0) and at most one particle file (part 1), each
    readable by VTK; returns the time steps."""
    series = _series(pvd)
    times = sorted({t for t, _, _ in series})
    assert len(times) >= 2 and [t for t, p, _ in series if p == PARTS["fluid"]] == times
    for t, part, name in series:
        assert part in PARTS.values()
        assert _read(pvd.parent / name).GetNumberOfCells() > 0
        assert (name.startswith("fluid_") if part == PARTS["fluid"] else name.startswith("particles_"))
    return times


def _snapshot(step):
    rng = np.random.default_rng(step)
    return {"step": step, "t": step * 1e-7, "dx_si": 0.5e-6, "origin_si": (-0.5e-6, 0.0, 0.0),
            "particles": {"position": rng.random((4, 3)) * 1e-5, "radius": np.full(4, 2.5e-6),
                          "velocity": rng.random((4, 3))},
            "fluid": {"u": rng.random((3, 5, 4, 6)), "solid_fraction": rng.random((5, 4, 6)),
                      "solid": (rng.random((5, 4, 6)) > 0.5).astype(np.uint8)}}


def test_vtk_files_read_back_with_names_units_and_index_order(tmp_path):
    w = VTKWriter(tmp_path)
    for s in (0, 10):
        w(_snapshot(s))
    pvd = w.close()
    assert _check_series(pvd) == [0.0, 10 * 1e-7]
    snap = _snapshot(10)
    fluid = _read(tmp_path / "fluid_00000010.vti")
    assert fluid.GetDimensions() == (6, 5, 7)             # points: one cell per lattice node
    # a cell is a node's volume: the centre of cell (0, 0, 0) is the snapshot's node centre
    assert fluid.GetSpacing() == (0.5e-6,) * 3
    np.testing.assert_allclose(np.array(fluid.GetOrigin()) + 0.25e-6, snap["origin_si"], atol=1e-18)
    cells = _arrays(fluid.GetCellData())
    assert set(cells) == set(FLUID_ARRAYS) == {"velocity [m/s]", "solid_fraction [1]", "wall [1]"}
    # VTK stores x fastest: reshaped (z, y, x) and transposed, each array is the node array given
    u = cells["velocity [m/s]"]
    assert u.shape == (5 * 4 * 6, 3)
    for i in range(3):
        np.testing.assert_array_equal(u[:, i].reshape(6, 4, 5).T, snap["fluid"]["u"][i])
    np.testing.assert_array_equal(cells["solid_fraction [1]"].reshape(6, 4, 5).T, snap["fluid"]["solid_fraction"])
    np.testing.assert_array_equal(cells["wall [1]"].reshape(6, 4, 5).T, snap["fluid"]["solid"])
    parts = _read(tmp_path / "particles_00000010.vtu")
    np.testing.assert_array_equal(vtk_to_numpy(parts.GetPoints().GetData()), snap["particles"]["position"])
    pts = _arrays(parts.GetPointData())
    assert set(pts) == set(PARTICLE_ARRAYS) == {"radius [m]", "velocity [m/s]"}
    np.testing.assert_array_equal(pts["radius [m]"], snap["particles"]["radius"])
    np.testing.assert_array_equal(pts["velocity [m/s]"], snap["particles"]["velocity"])




def test_clog_trial_vtk_output_is_read_by_vtk(tmp_path, monkeypatch):
    """A real trial (screening tier, reduced scene, D̄ = 0.25, ~220 steps): the fluid grid spans the cell, the wall mask
    is 0/1, the solid fraction in [0, 1], the flow moves, particles have radius d/2 = 2.5 µm and
    lie inside the grid; the .pvd indexes every snapshot in time order."""
    monkeypatch.setenv("NUMBA_NUM_THREADS", "1")     # the machine is shared
    camp = write_campaign(tmp_path, text=TINY_LBM.format(trials=1))
    r = run_clog("trial", str(camp), "--point", "phi=0.2", "--vtk", "out", "--every", "50",
                 cwd=tmp_path, timeout=1800)
    assert r.returncode == 0, r.stderr[-2000:]
    out = tmp_path / "out"
    times = _check_series(out / "trial.pvd")
    assert times == sorted(times) and len(times) >= 3
    series = _series(out / "trial.pvd")
    last_fluid = [f for _, p, f in series if p == PARTS["fluid"]][-1]
    fluid = _read(out / last_fluid)
    cells = _arrays(fluid.GetCellData())
    assert set(cells) == set(FLUID_ARRAYS)
    assert set(np.unique(cells["wall [1]"])) == {0.0, 1.0}
    assert 0.0 <= cells["solid_fraction [1]"].min() and cells["solid_fraction [1]"].max() <= 1.0
    assert np.abs(cells["velocity [m/s]"][:, 2]).max() > 0        # flow along z
    x0, x1, y0, y1, z0, z1 = fluid.GetBounds()
    n_particles = 0
    for _, part, name in series:
        if part != PARTS["particles"]:
            continue
        data = _read(out / name)
        pts = _arrays(data.GetPointData())
        assert set(pts) == set(PARTICLE_ARRAYS)
        np.testing.assert_allclose(pts["radius [m]"], 2.5e-6, rtol=1e-12)
        xyz = vtk_to_numpy(data.GetPoints().GetData())
        assert (xyz >= [x0, y0, z0]).all() and (xyz <= [x1, y1, z1]).all()
        n_particles = max(n_particles, len(xyz))
    assert n_particles >= 1, "no snapshot held a particle"
