"""Claims tell the truth: a trial is claimed when a worker starts it, so `clog status` shows what
runs and a second runner on the same store takes the queued trials; stale claims are retaken."""
from __future__ import annotations

import json
import os
import re
import socket
import subprocess
import time
from pathlib import Path

from campaign_helpers import SYN, clog_cmd, write_campaign
from clogcampaign.spec import load_campaign
from clogcampaign.status import status_table
from clogcampaign.store import CLAIM_TTL_S, Store, runner_identity


def _store(tmp_path) -> Store:
    st = Store(tmp_path / "s")
    st.create(SYN.format(name="s", trials=1, cost=0), "new")
    return st


def _dead_pid() -> int:
    p = subprocess.Popen(["true"])
    p.wait()
    return p.pid


def test_claim_refused_while_another_live_runner_holds_it(tmp_path):
    st = _store(tmp_path)
    a, b = runner_identity(), runner_identity()
    assert st.claim("t1", a)
    assert not st.claim("t1", b) and st.taken("t1", b) and not st.taken("t1", a)
    held = json.loads((st.claims_dir / "t1.claim").read_text())
    assert held["runner"] == a["runner"] and held["pid"] == os.getpid()
    assert held["worker_pid"] == os.getpid() and held["worker_host"] == socket.gethostname()
    st.release("t1", b)                          # not b's to release
    assert (st.claims_dir / "t1.claim").exists() and st.running() == {"t1"}
    st.release("t1", a)
    assert st.running() == set() and st.claim("t1", b)


def test_same_runner_takes_over_its_own_claim(tmp_path):
    """A re-executed trial (its worker job was cancelled) claims again under the same runner."""
    st = _store(tmp_path)
    a = runner_identity()
    assert st.claim("t1", a)
    assert st.claim("t1", a)


def test_claim_of_a_dead_runner_on_this_host_is_stale(tmp_path):
    st = _store(tmp_path)
    dead = dict(runner_identity(), pid=_dead_pid())
    assert st.claim("t1", dead)
    assert st.running() == set()
    other = runner_identity()
    assert not st.taken("t1", other) and st.claim("t1", other)
    st.release("t1")
    assert st.claim("t2", dead) and st.claim("t3", other)
    st.clear_stale()                             # a runner's start sweeps the dead one's claims
    assert {p.stem for p in st.claims_dir.glob("*.claim")} == {"t3"}


def test_claim_from_another_host_is_stale_only_after_the_ttl(tmp_path):
    st = _store(tmp_path)
    remote = dict(runner_identity(), host="elsewhere.invalid", pid=1)
    assert st.claim("t1", remote)
    me = runner_identity()
    assert not st.claim("t1", me)                # refreshed recently: alive
    path = st.claims_dir / "t1.claim"
    old = time.time() - CLAIM_TTL_S - 5
    os.utime(path, (old, old))
    st.refresh_claims(me)                        # touches only me's claims
    assert path.stat().st_mtime < time.time() - CLAIM_TTL_S
    assert st.claim("t1", me)
    os.utime(path, (old, old))
    st.refresh_claims(me)                        # the heartbeat keeps it alive
    assert path.stat().st_mtime > time.time() - 60


def test_a_recorded_trial_is_not_claimed(tmp_path):
    st = _store(tmp_path)
    st.write_record("t1", {"status": "done"})
    me = runner_identity()
    assert st.taken("t1", me) and not st.claim("t1", me)
    assert not (st.claims_dir / "t1.claim").exists()


FOUR_SLOW = """\
name: four
seed: 5
trials: 4
model: synthetic-logistic
synthetic: {phi50: 0.1, width: 0.03, cost_seconds: 12}
grid:
  phi: [0.1]
"""


def test_status_is_true_and_a_second_runner_takes_the_queued_trials(tmp_path):
    """Two runners of one worker each on one store, 4 slow trials: at no moment are more trials
    claimed than workers run (the old driver claimed every submitted trial up front: 4 here, and
    `clog status` said so), so each runner takes queued trials: each runs ≈ 2, none runs twice
    (the counts add up to 4 records)."""
    camp = write_campaign(tmp_path, text=FOUR_SLOW)
    spec, _ = load_campaign(camp)
    store = tmp_path / "shared"
    st = Store(store)
    procs = [subprocess.Popen(clog_cmd("run", str(camp), "--store", str(store), "--workers", "1",
                                       "--no-progress"), cwd=tmp_path, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(2)]
    most, status = 0, None
    deadline = time.time() + 600
    while any(p.poll() is None for p in procs) and time.time() < deadline:
        n = len(st.running()) if st.claims_dir.exists() else 0
        most = max(most, n)
        if n and status is None:     # what `clog status` prints, read at once (the CLI's start-up
            status = status_table(spec, st)   # on a loaded machine outlasts the run)
        time.sleep(0.05)
    outs = [p.communicate(timeout=60) for p in procs]
    assert all(p.returncode == 0 for p in procs), outs
    assert 1 <= most <= 2, most
    m = re.search(r"(\d+) running", status or "")
    assert m and 1 <= int(m.group(1)) <= 2, status
    ran = [int(o[0].split("ran ")[1].split(";")[0]) for o in outs]
    assert sum(ran) == 4 and min(ran) >= 1, ran
    assert len(list((store / "trials").glob("*.json"))) == 4
    assert not list((store / "claims").glob("*.claim"))


class _PoolModel:
    """An executor that behaves as a pool of ``workers`` processes that start a queued trial the
    moment one is free (claiming it, as ``claim_and_execute`` does) and hand the finished one to
    the driver afterwards. It runs synchronously: ``wait_any`` finishes the oldest trial, lets the
    freed worker start the next queued one, and only then returns, so the driver releases the
    finished trial's claim after that start, as a slow driver on a loaded machine does."""

    def __init__(self, workers):
        from concurrent.futures import Future
        from clogcampaign.runner import execute_trial
        self.Future, self.workers, self._execute = Future, workers, execute_trial
        self.queued, self.running = [], []
        self.most_claims = 0

    def _start(self):
        while self.queued and len(self.running) < self.workers:
            f, args = self.queued.pop(0)
            root, owner, _, trial_id = args[:4]
            claimed = Store(Path(root)).claim(trial_id, owner)
            self.running.append((f, args, claimed))
            self.most_claims = max(self.most_claims, len(Store(Path(root)).running()))

    def submit(self, *args):
        f = self.Future()
        self.queued.append((f, args))
        self._start()
        return f

    def keep_alive(self):
        pass

    def wait_any(self, futures):
        f, args, claimed = self.running.pop(0)
        f.set_result(self._execute(*args[2:]) if claimed else {"trial_id": args[3], "skipped": "x"})
        self._start()
        return {f}

    def shutdown(self, kill=False):
        pass


def test_a_worker_never_holds_two_claims_between_trials(tmp_path, monkeypatch):
    """The driver submits no more trials than it has worker slots: with a trial queued behind the
    running one, the freed worker claims it before the driver has released the finished trial's
    claim (two claims for one worker: the `most` of 3 that two one-worker runners showed)."""
    from clogcampaign import runner
    models = []
    monkeypatch.setattr(runner, "_LocalExecutor", lambda w: models.append(_PoolModel(w)) or models[-1])
    camp = write_campaign(tmp_path, trials=1, cost=0)
    spec, text = load_campaign(camp)
    st = Store(tmp_path / "s")
    st.create(text, "new")
    summary = runner.run_campaign(spec, text, st, workers=1, progress=False, max_trials=4)
    assert summary.ran == 4 and models[0].most_claims == 1, (summary, models[0].most_claims)
    assert st.running() == set()
