"""``clog bench workers``: the same checkpointed trial state timed as 1 process × 2 threads and
2 processes × 1 thread (the timing itself is not asserted: the counts, layouts and windows are)."""
from __future__ import annotations

import json

import pytest

from campaign_helpers import TINY_LBM, run_clog, write_campaign
from clogcampaign.expand import trials as expand_trials
from clogcampaign.models.lbm_dem import build_scene
from clogcampaign.spec import load_campaign
from clogcampaign.store import Store
from solver.trial.run import Trial, checkpoint_progress
from solver.trial.timing import time_trial_steps

pytestmark = pytest.mark.usefixtures("one_numba_thread")


class _Once:
    """Saves once, at step 120, and stops the trial there."""
    every_seconds, every_steps = 1e9, 120

    class Stop(Exception):
        pass

    def load(self):
        return None

    def save(self, data):
        self.blob = data
        raise self.Stop


def _store_with_checkpoint(tmp_path):
    camp = write_campaign(tmp_path, text=TINY_LBM.format(trials=1))
    spec, text = load_campaign(camp)
    st = Store(tmp_path / "s")
    st.create(text, "new")
    t = expand_trials(spec)[0]
    scene = build_scene(spec, t.point.params)
    ck = _Once()
    with pytest.raises(_Once.Stop):
        Trial(scene, t.seed).run(checkpoint=ck)
    st.checkpoints_dir.mkdir(exist_ok=True)
    (st.checkpoints_dir / f"{t.trial_id}.ckpt").write_bytes(ck.blob)
    return st, scene, t.seed, ck.blob


def test_timing_resumes_at_the_checkpoint_and_counts_its_steps(tmp_path):
    _, scene, seed, blob = _store_with_checkpoint(tmp_path)
    assert checkpoint_progress(blob)["step"] == 120
    out = time_trial_steps(scene, seed, blob, warm=5, steps=20)
    assert (out["step0"], out["steps"]) == (120, 20)
    assert out["seconds"] > 0 and out["t_end"] > out["t_start"] and out["n_particles"] > 0
    with pytest.raises(ValueError, match="the trial ended"):      # ~220 steps in all at D̄ 0.25
        time_trial_steps(scene, seed, blob, warm=5, steps=5000)


def test_the_layouts_alternate_and_throughput_sums_the_concurrent_processes(tmp_path, monkeypatch):
    """The rounds and the sums, with the processes' timings given (no process is started)."""
    import clogcampaign.bench_workers as bw
    st, *_ = _store_with_checkpoint(tmp_path)
    rate = {2: 50.0, 1: 40.0}                          # steps/s of a process by its threads
    launched = []

    def fake(store_dir, ck, warm, steps, n, k):
        launched.append((n, k))
        return [{"threads": k, "step0": 120, "steps": steps, "ms_per_step": 1e3 / rate[k],
                 "steps_per_s": rate[k], "n_particles": 9, "t_start": 10.0 + i, "t_end": 20.0 + i}
                for i in range(n)]
    monkeypatch.setattr(bw, "_launch", fake)
    rows = bw.run_workers_bench(st.root, None, 5, 20, cores=2)
    assert launched == [(1, 2), (2, 1), (1, 2)]
    procs = [x for x in rows if x["kind"] == "process"]
    assert [(x["round"], x["layout"]) for x in procs] == [(1, "1 × 2"), (2, "2 × 1"), (2, "2 × 1"), (3, "1 × 2")]
    assert procs[1]["window_overlap"] == pytest.approx(9.0 / 11.0)   # windows 10–20 and 11–21
    tput = {x["layout"]: x for x in rows if x["kind"] == "throughput"}
    assert (tput["1 × 2"]["rounds"], tput["1 × 2"]["steps_per_s"], tput["1 × 2"]["ratio_vs_1x"]) == (2, 50.0, 1.0)
    assert (tput["2 × 1"]["steps_per_s"], tput["2 × 1"]["ratio_vs_1x"]) == (80.0, pytest.approx(1.6))


def test_bench_workers_times_a_real_process_and_refuses_a_store_without_a_checkpoint(tmp_path):
    st, *_ = _store_with_checkpoint(tmp_path)
    out = tmp_path / "w.json"
    r = run_clog("bench", "workers", str(st.root), "--warm", "5", "--steps", "20", "--cores", "1",
                 "--json", str(out), cwd=tmp_path, timeout=600)
    assert r.returncode == 0, r.stderr
    rows = json.loads(out.read_text())
    assert [(x["kind"], x["layout"]) for x in rows] == [("process", "1 × 1"), ("throughput", "1 × 1")]
    assert (rows[0]["threads"], rows[0]["step0"], rows[0]["steps"]) == (1, 120, 20)
    # a checkpoint of no trial of this campaign, then nothing to time: one line naming the
    # option, exit 2, nothing started
    alien = tmp_path / "0123abcd.ckpt"
    alien.write_bytes(next(st.checkpoints_dir.glob("*.ckpt")).read_bytes())
    bad = run_clog("bench", "workers", str(st.root), "--checkpoint", str(alien), cwd=tmp_path)
    assert bad.returncode == 2 and "--checkpoint" in bad.stderr and "not a trial of" in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1
    next(st.checkpoints_dir.glob("*.ckpt")).unlink()
    bad = run_clog("bench", "workers", str(st.root), cwd=tmp_path)
    assert bad.returncode == 2 and "--checkpoint" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1
