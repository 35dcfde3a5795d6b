"""``clog status --progress``: where each running or interrupted trial had got to, read from its
checkpoint (the reader itself is pinned against a real trial in test_trial_run.py)."""
from __future__ import annotations

import numpy as np

from campaign_helpers import TINY_LBM, run_clog, write_campaign
from clogcampaign.expand import trials as expand_trials
from clogcampaign.spec import load_campaign
from clogcampaign.store import Store
from solver.trial.checkpoint import dumps
from solver.trial.run import SOLVER_VERSION


def _checkpoint(step, D, exits, wall):
    """The bytes of a checkpoint with just the fields the progress reader reads."""
    return dumps({"format": SOLVER_VERSION, "seed": 5, "wall_before": wall,
                  "progress": {"t": 1.5e-3, "D": D, "exit_times": np.linspace(1e-3, 1.4e-3, exits),
                               "n_present": 30, "n_moving": 20, "state": "flowing"},
                  "counters": {"step_no": step, "n_injected": 32}})


def test_status_progress_reads_each_checkpoint_and_names_a_bad_one(tmp_path):
    camp = write_campaign(tmp_path, text=TINY_LBM.format(trials=3))
    spec, text = load_campaign(camp)
    store = tmp_path / "s"
    st = Store(store)
    st.create(text, "new")
    ids = [t.trial_id for t in expand_trials(spec)]
    st.checkpoints_dir.mkdir(exist_ok=True)
    (st.checkpoints_dir / f"{ids[1]}.ckpt").write_bytes(_checkpoint(4000, 12.5, 2, 80.0))
    (st.checkpoints_dir / f"{ids[2]}.ckpt").write_bytes(b"not a checkpoint")
    (st.checkpoints_dir / f"{ids[0]}.ckpt").write_bytes(_checkpoint(4000, 0.1, 2, 80.0))
    plain = run_clog("status", str(store), cwd=tmp_path, check=True)
    assert "3 pending of 3" in plain.stdout
    assert f"3 trial(s) with a checkpoint: `clog status {store} --progress`" in plain.stdout
    r = run_clog("status", str(store), "--progress", cwd=tmp_path, check=True)
    lines = r.stdout.splitlines()
    assert "3 trial(s) with a checkpoint (where each had got to when it was written):" in lines
    good = next(x for x in lines if " trial 1: " in x)
    assert good.startswith("  w_d=2 phi=0.2 St=0.3 trial 1: interrupted (`clog run` resumes it from here); ")
    assert ("D̄ 12.5 of 0.25, 2 exits, 32 injected, 30 present (20 moving), criterion flowing; "
            "step 4000, t 1.5 ms, 80 s of wall time, 0.02 s/step; checkpoint ") in good
    assert "more to D̄" not in good                     # past stop D̄: nothing left to project
    # 0.15 of D̄ left at 4000 steps per 0.1 D̄ and 0.02 s per step: 6000 steps, 120 s
    early = next(x for x in lines if " trial 0: " in x)
    assert "0.02 s/step, about 2 min more to D̄ 0.25 at its rate so far (sooner if it clogs)" in early
    bad = next(x for x in lines if " trial 2: " in x)
    assert "unreadable checkpoint" in bad and str(st.checkpoints_dir / f"{ids[2]}.ckpt") in bad
    assert not (store / "dataset.nc").exists()          # status reads, never writes
