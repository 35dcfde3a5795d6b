"""The coupled step's Σε-workspace shortcut (``NodeMap.near``: particles whose node sets cannot
overlap another's skip the workspace) against every particle on the workspace path, bit for bit,
over coupled steps (shared nodes, moving particles, a particle leaving the map). Single-threaded,
tiny reduced test cell."""
import numpy as np
import pytest

import solver.coupling.system as system
from solver.coupling.bench import _fill
from solver.trial.run import Scene, Trial

SCENE = dict(w_d=1.8, St=0.1, phi=0.2, stop_D=200.0, resolution=6, h_d=6.0, l_d=8.0,
             ridge_count=2)


pytestmark = pytest.mark.usefixtures("one_numba_thread")


def test_near_shortcut_step_bit_identical_to_workspace_for_all(monkeypatch):
    build = system.build_node_map

    def all_near(*a, **k):
        m = build(*a, **k)
        m.near[:] = 1
        return m
    sysms = []
    for _ in range(2):
        tr = Trial(Scene(**SCENE), 4)
        _fill(tr, SCENE["phi"])
        sysms.append(tr.system)
    a, b = sysms
    assert a.state.n > 10 and np.array_equal(a.state.position, b.state.position)
    seen = {}       # B, u_s and Σε as each system's LBM step sees them (zeroed at the step's end)
    for name, s in (("a", a), ("b", b)):
        def lbm_step(n=1, s=s, name=name, step=s.fluid.step):
            seen[name] = (s.fluid.B.copy(), s.fluid.us.copy())
            step(n)
        monkeypatch.setattr(s.fluid, "step", lbm_step)

    def step_b(k):
        with monkeypatch.context() as mp:
            mp.setattr(system, "build_node_map", all_near)
            b.step(k)
    for block in range(3):
        a.step(8)
        step_b(8)
        assert (b._map.near == 1).all()
        if block == 0:              # a particle leaves the map: its nodes must be cleared
            for s in (a, b):
                s.state.alive[3] = 0
        assert np.array_equal(seen["a"][0], seen["b"][0]) and seen["a"][0].any()
        assert np.array_equal(seen["a"][1], seen["b"][1])
        assert np.array_equal(a.psm_weight(), seen["a"][0])     # rebuilt from the map, same bits
        assert np.array_equal(a.hydro_force_si, b.hydro_force_si)
        assert np.array_equal(a.state.position, b.state.position)
        assert np.array_equal(np.stack(a.fluid.f), np.stack(b.fluid.f))
        assert np.array_equal(a.solid_fraction(), b.solid_fraction())
    m = a._map
    assert (m.near > 0).any() and (m.near == 0).any()          # both scatter paths exercised
    assert ((m.share > 0) & (m.share < 1)).any()                # shared nodes present
    # the LBM saw B and u_s only on the current map's nodes; after the step nothing holds them
    outside = np.ones(a.grid.size, bool)
    outside[m.node] = False
    assert not seen["a"][0].reshape(-1)[outside].any()
    assert not seen["a"][1].reshape(3, -1)[:, outside].any()
    assert not a.coupler.eps_sum.any() and not a.fluid.B.any() and not a.fluid.us.any()
