"""CoupledSystem (solver.coupling.system): momentum conservation of the join, the partial PSM-flag
update against the LBM's full rescan, compaction. Runs single-threaded (the machine is shared:
tiny parallel regions on an oversubscribed core cost milliseconds each)."""
import numpy as np
import pytest

from solver.coupling.system import CoupledSystem
from solver.coupling.units import LatticeUnits
from solver.dem import make_state

N = 6
D = 5e-6
DX = D / N
NU = 1e-6
DT = (1.0 / 6.0) * DX * DX / NU
UNITS = LatticeUnits(DX, DT, 1000.0)


pytestmark = pytest.mark.usefixtures("one_numba_thread")


def _box(pos_lu, vel, shape=(24, 24, 24), **kw):
    st = make_state(np.asarray(pos_lu, float) * DX, D / 2, 3500.0, velocity=vel)
    return CoupledSystem.periodic_box(shape, UNITS, st, **kw)


def _momentum(cs):
    rho, u = cs.fluid.fields()
    fluid = (rho * u).reshape(3, -1).sum(1) * UNITS.rho_si * DX ** 4 / DT
    s = cs.state
    live = s.alive > 0
    return fluid + (s.mass[live, None] * s.velocity[live]).sum(0)


def test_total_momentum_conserved():
    """Fluid + particle momentum is conserved by the PSM exchange to round-off: the force given
    to the particle is exactly the momentum the solid operator took from the fluid (signs and
    SI conversion of the gather). Tolerance 1e-9 of the initial momentum (round-off ~1e-13)."""
    cs = _box([[12.0, 12.3, 11.7], [12.2, 12.0, 4.0]], [[0, 0, 0.02], [0.0, 0.01, 0.0]])
    p0 = _momentum(cs)
    cs.step(60)
    p1 = _momentum(cs)
    scale = np.abs(p0).max()
    assert np.all(np.abs(p1 - p0) <= 1e-9 * scale)
    # the moving sphere is decelerated by the fluid: drag opposes its motion
    assert 0 < cs.state.velocity[0, 2] < 0.02
    assert cs.hydro_force_si[0, 2] < 0


def test_partial_flag_update_matches_full_rescan(monkeypatch):
    """Setting the PSM line flags only on the mapped lines (Fluid.mark_psm_lines) gives the
    bit-identical fluid and particle state as a full rescan of the domain (Fluid.update_flags)
    after every scatter. The mapped lines are a superset of the lines with B > 0 (a segment whose
    nodes all have ε = 0 is flagged too, and runs there as plain fluid)."""
    from solver.lbm.flags import PSM
    a = _box([[12.0, 10.0, 11.0]], [[0.01, 0.0, 0.03]])
    b = _box([[12.0, 10.0, 11.0]], [[0.01, 0.0, 0.03]])
    monkeypatch.setattr(b.fluid, "mark_psm_lines", lambda lines: b.fluid.update_flags())
    for _ in range(30):
        a.step(1)
        b.step(1)
        fa, fb = a.fluid.flags, b.fluid.flags
        assert np.array_equal(fa & ~PSM, fb & ~PSM)
        assert np.all(fa[(fb & PSM) != 0] & PSM) and (fb & PSM).any()
    assert all(np.array_equal(fa, fb) for fa, fb in zip(a.fluid.f, b.fluid.f))
    assert np.array_equal(a.state.position, b.state.position)


def test_compact_drops_removed_and_keeps_the_rest():
    cs = _box([[12.0, 12.0, 23.8], [12.0, 12.0, 8.0]], [[0, 0, 1.0], [0, 0, 0.0]])
    removed = cs.step(3)
    assert list(removed) == [0]                       # crossed z = l = 24 δx
    assert np.isfinite(cs.state.exit_time[0])
    kept = cs.state.position[1].copy()
    assert cs.compact() == 1
    assert cs.state.n == 1 and np.array_equal(cs.state.position[0], kept)
    cs.step(2)
    assert np.all(np.isfinite(cs.state.position))
