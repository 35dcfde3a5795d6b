"""The default PSM merge gap (``solver.lbm.fluid.PSM_MERGE_GAP``) is a change of the arithmetic,
not of the physics: in the golden trial's scene (tests/test_golden_trial.py) it must give the
forces of gap 0 to 1e-12 relative and the same outcome (issue 13's bar for a change that moves
round-off; the node-level check, 1e-15 absolute, is in tests/test_lbm_core.py)."""
import numpy as np
import pytest

from solver.lbm.fluid import PSM_MERGE_GAP
from solver.lbm.flags import PSM
from solver.trial.run import Scene, Trial
from test_golden_trial import SCENE, SEED


pytestmark = pytest.mark.usefixtures("one_numba_thread")


def _trial(gap: int) -> Trial:
    tr = Trial(Scene(**SCENE), SEED)
    tr.system.fluid.psm_merge_gap = gap
    return tr


def _psm_runs(tr: Trial) -> int:
    fl = tr.system.fluid
    return int(fl.nruns[(fl.flags & PSM) != 0].sum())


def test_default_gap_forces_agree_with_gap_zero_to_1e_12():
    """From the same state (the golden trial after 600 steps with gap 0: particles injected,
    lines fragmented), 20 LBM steps with either gap give forces within 1e-12 of the largest.
    (Run apart from the start, the two trials drift apart as any perturbed trajectory does:
    1.9e-12 of the largest force after 600 steps: the round-off difference grows along the
    trajectory as any perturbation does.)"""
    assert PSM_MERGE_GAP > 0
    a = _trial(0)
    for _ in range(600):              # the trial loop's injection and steps, without the rest
        if a.step_no >= a.next_inject:
            a._inject()
        a.system.step(1)
        a.step_no += 1
    assert int(a.system.state.alive.sum()) >= 5
    b = _trial(PSM_MERGE_GAP)
    b.load_state_dict(a.state_dict())
    assert b.system.fluid.psm_merge_gap == PSM_MERGE_GAP
    fewer_runs = 0
    worst = 0.0
    for _ in range(20):
        a.system.step(1)
        b.system.step(1)
        fewer_runs += _psm_runs(b) < _psm_runs(a)
        fa, fb = a.system.hydro_force_si, b.system.hydro_force_si
        scale = np.abs(fa).max()
        assert scale > 0
        worst = max(worst, float(np.abs(fa - fb).max() / scale))
    assert fewer_runs > 0, "the gap merged no run: the test did not exercise it"
    assert worst <= 1e-12, f"forces differ by {worst:.2e} of the largest"


def test_default_gap_gives_the_same_outcome_as_gap_zero():
    out = {}
    for gap in (0, PSM_MERGE_GAP):
        r = _trial(gap).run()
        out[gap] = (r.status, bool(r.clogged))
    assert out[0] == out[PSM_MERGE_GAP]
    assert out[0][0] == "done"
