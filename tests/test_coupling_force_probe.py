"""CoupledSystem.force_probe (docs/design.md §8 item 12): one step's hydrodynamic force under
another sharing rule from the same state, with the state left as it was."""
import numpy as np
import pytest

from solver import Scene
from solver.trial.run import Trial

pytestmark = pytest.mark.usefixtures("one_numba_thread")

FLOW = dict(w_d=2.0, phi=0.2, St=0.3, resolution=6, h_d=4.0, l_d=8.0, ridge_count=1, stop_D=1.0)


def _state(tr):
    s = tr.system.dem.state
    # the populations, not the whole buffer: its padding between them is never initialised
    return (np.stack(tr.system.fluid.f), s.position.copy(), s.velocity.copy(),
            tr.system.hydro_force_si.copy())


def test_probe_leaves_the_trajectory_bit_identical_and_the_linear_probe_is_the_step():
    """From the same state at the end of a short trial: probing with tclb and linear, then 20 steps,
    gives populations, positions, velocities and forces bit-identical to 20 steps without the
    probes; the linear probe's force equals the force the next real step gathers, bit for bit;
    tclb's forces differ from it (its reach and sharing rule are another map)."""
    runs = []
    for probe in (False, True):
        tr = Trial(Scene(**FLOW), 7)
        assert tr.run().status == "done"
        if probe:
            F_lin, _ = tr.system.force_probe("linear")
            F_tclb, _ = tr.system.force_probe("tclb")
            assert tr.system.psm_weight().max() == 1.0     # the last step's map is still there
        tr.system.step(1)
        F_step = tr.system.hydro_force_si[np.flatnonzero(tr.system.dem.state.alive)].copy()
        tr.system.step(19)
        runs.append((_state(tr), F_step))
        if probe:
            assert np.array_equal(F_lin, F_step)
            assert F_tclb.shape == F_lin.shape and not np.allclose(F_tclb, F_lin, rtol=1e-3, atol=0.0)
    (a, fa), (b, fb) = runs
    assert all(np.array_equal(x, y) for x, y in zip(a, b)) and np.array_equal(fa, fb)
    with pytest.raises(Exception, match="mapping"):
        Trial(Scene(**FLOW), 3).system.force_probe("nearest")


def test_interior_density_follows_compaction():
    """CoupledSystem.interior_density: per mapped particle the mean ρ over the nodes it covers
    fully (its own ε = 1), by state index; after a particle leaves and the state is compacted,
    the others' indices follow their rows and the one dropped reads −1."""
    tr = Trial(Scene(**FLOW), 7)
    assert tr.run().status == "done"
    sysm = tr.system
    rho, _ = sysm.fluid.fields()
    idx, rin = sysm.interior_density(rho)
    m = sysm._map
    owner = np.repeat(np.arange(m.n_particles), np.diff(m.offsets))
    for p in range(m.n_particles):
        full = (owner == p) & (m.eps >= 1.0 - 1e-12)
        if full.any():           # the same sum in another order: round-off
            assert abs(rin[p] - rho.reshape(-1)[m.node[full]].mean()) <= 1e-14
        else:
            assert np.isnan(rin[p])
    assert np.isfinite(rin).any()
    gone = int(idx[1])
    pos_before = sysm.dem.state.position[idx].copy()
    sysm.dem.state.alive[gone] = 0
    assert sysm.compact() == 1
    idx2, rin2 = sysm.interior_density(rho)
    assert idx2[1] == -1 and np.array_equal(rin2, rin, equal_nan=True)
    keep = idx2 >= 0
    assert np.array_equal(sysm.dem.state.position[idx2[keep]], pos_before[keep])
