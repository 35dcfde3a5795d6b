"""Runner and store: resumable after SIGKILL, concurrent-safe, order/worker independent, Dask."""
from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from campaign_helpers import clog_cmd, run_clog, write_campaign
from clogcampaign.expand import trials as expand_trials
from clogcampaign.runner import run_campaign
from clogcampaign.spec import load_campaign
from clogcampaign.store import Store

OUTCOME_VARS = ["clogged", "status", "t_clog", "D_clog", "D_end", "seed", "trial_id", "ts_exits"]


def _outcomes(path: Path) -> xr.Dataset:
    with xr.open_dataset(path) as ds:
        out = ds[OUTCOME_VARS].load()
    out.attrs = {}  # creation time etc. legitimately differ
    return out


def _run_inprocess(campaign: Path, store: Path, workers=1, executor="local"):
    spec, text = load_campaign(campaign)
    st = Store(store)
    st.create(text, st.check_campaign(text))
    summary = run_campaign(spec, text, st, workers=workers, executor=executor, progress=False)
    from clogcampaign.collect import collect
    collect(spec, text, st)
    return summary


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    d = tmp_path_factory.mktemp("ref")
    camp = write_campaign(d, trials=3)
    _run_inprocess(camp, d / "store", workers=1)
    return camp.read_text(), _outcomes(d / "store" / "dataset.nc")


def test_dataset_schema(reference, tmp_path):
    camp = write_campaign(tmp_path, trials=3)
    _run_inprocess(camp, tmp_path / "s")
    ds = xr.open_dataset(tmp_path / "s" / "dataset.nc")
    assert dict(ds.sizes) == {"phi": 4, "w_d__St": 2, "mu": 2, "trial": 3, "sample": 50}
    assert ds["clogged"].dtype == bool and ds["seed"].dtype == np.uint64
    assert list(ds["w_d"].values) == [1.8, 2.4] and list(ds["St"].values) == [0.1, 0.2]
    assert ds.attrs["synthetic"] == "yes" and "SYNTHETIC" in ds.attrs["title"]
    assert ds.attrs["campaign_hash"] and ds.attrs["code_version"] and ds.attrs["created"]
    assert ds["t_clog"].attrs["units"] == "s" and ds["D_clog"].attrs["long_name"]
    assert (ds["status"] == "done").all()
    # clog times exist exactly where clogged, D̄ below the stop distance
    clogged = ds["clogged"].values
    assert np.isfinite(ds["D_clog"].values[clogged]).all() and np.isnan(ds["D_clog"].values[~clogged]).all()
    assert (ds["D_clog"].values[clogged] < ds.attrs["stop_D"]).all()
    # seeds are distinct across trials
    assert len(np.unique(ds["seed"].values)) == ds["seed"].size


def test_results_independent_of_worker_count_and_executor(reference, tmp_path):
    _, ref = reference
    camp = write_campaign(tmp_path, trials=3)
    _run_inprocess(camp, tmp_path / "w3", workers=3)
    xr.testing.assert_identical(_outcomes(tmp_path / "w3" / "dataset.nc"), ref)


def test_dask_local_cluster_gives_same_dataset(reference, tmp_path):
    pytest.importorskip("dask.distributed")
    _, ref = reference
    camp = write_campaign(tmp_path, trials=3)
    _run_inprocess(camp, tmp_path / "dask", workers=2, executor="dask")
    xr.testing.assert_identical(_outcomes(tmp_path / "dask" / "dataset.nc"), ref)


def test_sigkill_at_random_moments_then_resume_is_identical(tmp_path):
    camp = write_campaign(tmp_path, trials=3, cost=0.1)
    rng = random.Random(1234)
    store = tmp_path / "killed"
    total = 4 * 2 * 2 * 3
    # kill -9 the whole run (driver and workers) when a random number of trials has finished,
    # and at random instants in between
    targets = sorted(rng.sample(range(2, total - 4), 4))
    kills = 0
    for target in targets:
        p = subprocess.Popen(clog_cmd("run", str(camp), "--store", str(store), "--workers", "2",
                                      "--no-progress"), cwd=tmp_path, start_new_session=True,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.time() + 60
        while p.poll() is None and time.time() < deadline:
            n = len(list((store / "trials").glob("*.json"))) if (store / "trials").exists() else 0
            if n >= target:
                time.sleep(rng.uniform(0.0, 0.15))
                break
            time.sleep(0.02)
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            kills += 1
        p.wait()
    assert kills >= 3, "the run finished before it could be killed"
    r = run_clog("run", str(camp), "--store", str(store), "--no-progress", cwd=tmp_path, check=True)
    assert "ran" in r.stdout
    n_records = len(list((store / "trials").glob("*.json")))
    assert n_records == 4 * 2 * 2 * 3
    got = _outcomes(store / "dataset.nc")
    uninterrupted = tmp_path / "clean"
    _run_inprocess(camp, uninterrupted, workers=2)
    xr.testing.assert_identical(got, _outcomes(uninterrupted / "dataset.nc"))


def test_two_concurrent_runs_never_run_a_trial_twice(tmp_path):
    # trials are claimed when a worker starts them, so the run must outlast the start-up skew of
    # the two runners' workers for both to take part (48 × 0.5 s)
    camp = write_campaign(tmp_path, trials=3, cost=0.5)
    store = tmp_path / "shared"
    procs = [subprocess.Popen(clog_cmd("run", str(camp), "--store", str(store), "--workers", "1",
                                       "--no-progress"), cwd=tmp_path, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(2)]
    outs = [p.communicate(timeout=180) for p in procs]
    assert all(p.returncode == 0 for p in procs), outs
    ran = [int(o[0].split("ran ")[1].split(";")[0]) for o in outs]
    total = 4 * 2 * 2 * 3
    assert sum(ran) == total and min(ran) > 0, ran
    assert len(list((store / "trials").glob("*.json"))) == total
    assert not list((store / "claims").glob("*.claim"))


def test_store_refuses_a_different_campaign(tmp_path):
    camp = write_campaign(tmp_path, trials=2)
    store = tmp_path / "s"
    assert run_clog("run", str(camp), "--store", str(store), "--no-progress", cwd=tmp_path).returncode == 0
    before = sorted(p.name for p in (store / "trials").iterdir())
    camp.write_text(camp.read_text().replace("seed: 11", "seed: 12"))
    r = run_clog("run", str(camp), "--store", str(store), "--no-progress", cwd=tmp_path)
    assert r.returncode == 2 and "different campaign" in r.stderr and "seed: 12" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert sorted(p.name for p in (store / "trials").iterdir()) == before
    r = run_clog("run", str(camp), "--store", str(store), "--no-progress", "--force-new", cwd=tmp_path)
    assert r.returncode == 0
    assert "seed: 12" in (store / "campaign.yaml").read_text()


def test_corrupt_record_is_detected_reported_and_rerun(tmp_path):
    camp = write_campaign(tmp_path, trials=2)
    store = tmp_path / "s"
    run_clog("run", str(camp), "--store", str(store), "--no-progress", cwd=tmp_path, check=True)
    ref = _outcomes(store / "dataset.nc")
    recs = sorted((store / "trials").glob("*.json"))
    recs[0].write_bytes(recs[0].read_bytes()[:40])            # truncated
    body = json.loads(recs[1].read_text())
    body["payload"] = body["payload"].replace('"status": "done"', '"status": "failed"')  # tampered
    assert '"status": "failed"' in body["payload"]
    recs[1].write_text(json.dumps(body))
    r = run_clog("run", str(camp), "--store", str(store), "--no-progress", cwd=tmp_path, check=True)
    assert r.stderr.count("corrupt trial record") == 2
    assert "ran 2;" in r.stdout
    xr.testing.assert_identical(_outcomes(store / "dataset.nc"), ref)


def test_status_and_collect_commands(tmp_path):
    camp = write_campaign(tmp_path, trials=2)
    store = tmp_path / "s"
    spec, text = load_campaign(camp)
    st = Store(store)
    st.create(text, "new")
    run_campaign(spec, text, st, progress=False, max_trials=5)
    r = run_clog("status", str(store), cwd=tmp_path, check=True)
    assert "5 done" in r.stdout and f"{len(expand_trials(spec)) - 5} pending" in r.stdout
    r = run_clog("collect", str(store), cwd=tmp_path, check=True)
    ds = xr.open_dataset(store / "dataset.nc")
    assert int((ds["status"] == "done").sum()) == 5 and int((ds["status"] == "pending").sum()) == 27


def test_seed_derivation_is_content_addressed():
    from clogcampaign.spec import parse_campaign
    from campaign_helpers import SYN
    a = expand_trials(parse_campaign(SYN.format(name="a", trials=2, cost=0)))
    # reordering a grid axis changes neither identities nor seeds of the same points
    text = SYN.format(name="a", trials=2, cost=0).replace("[0.04, 0.08, 0.12, 0.16]", "[0.16, 0.04, 0.12, 0.08]")
    b = expand_trials(parse_campaign(text))
    ka = {(t.point.key(), t.trial): (t.trial_id, t.seed) for t in a}
    kb = {(t.point.key(), t.trial): (t.trial_id, t.seed) for t in b}
    assert ka == kb
    assert len({s for _, s in ka.values()}) == len(ka)


_WORKER_THREADS_PROBE = r"""
import os, sys
from clogcampaign.runner import _worker_init
import numba, numpy as np
_worker_init(int(sys.argv[1]))

@numba.njit(parallel=True)
def total(a):
    s = 0.0
    for i in numba.prange(a.size):
        s += a[i]
    return s

print(total(np.ones(64)), numba.get_num_threads())
"""


@pytest.mark.parametrize("env, asked, expected", [("1", 2, 1), (None, 1, 1), (None, 2, 2)])
def test_worker_threads_respect_numba_env(tmp_path, env, asked, expected):
    """A pool worker's Numba thread count is min(asked, a user-set NUMBA_NUM_THREADS), and a
    parallel kernel then runs: Numba refuses a NUMBA_NUM_THREADS changed after its import (the
    tier-check runs under NUMBA_NUM_THREADS=1 failed every trial that way)."""
    script = tmp_path / "probe.py"
    script.write_text(_WORKER_THREADS_PROBE)
    environ = {k: v for k, v in os.environ.items() if k != "NUMBA_NUM_THREADS"}
    if env is not None:
        environ["NUMBA_NUM_THREADS"] = env
    out = subprocess.run([sys.executable, str(script), str(asked)], capture_output=True, text=True,
                         env=environ, timeout=120)
    assert out.returncode == 0, out.stderr.strip().splitlines()[-1:]
    assert out.stdout.split() == ["64.0", str(expected)]


def test_retry_failed_reruns_a_failed_trial_and_keeps_its_failed_record(tmp_path):
    """``clog run --retry-failed``: a trial recorded as failed runs again (the record now its
    new outcome) and the failed record is kept beside it as ``<id>.failed-1``; the others are
    not rerun. (The runner's claim check read the failed record as taken before.)"""
    text = ("name: rf\nseed: 4\ntrials: 2\nmodel: synthetic-logistic\n"
            "synthetic: {phi50: 0.12, width: 0.03}\ngrid: {phi: [0.1, 0.2]}\n")
    camp = write_campaign(tmp_path, name="rf", text=text)
    run_clog("run", str(camp), "--no-progress", cwd=tmp_path, check=True)
    store = Store(tmp_path / "runs" / "rf")
    t = expand_trials(load_campaign(camp)[0])[1]
    rec = store.read_record(t.trial_id)
    store.write_record(t.trial_id, dict(rec, status="failed", failure_reason="test"))
    others = {p.name: p.stat().st_mtime_ns for p in store.trials_dir.glob("*.json")
              if p.stem != t.trial_id}
    r = run_clog("run", str(camp), "--retry-failed", "--no-progress", cwd=tmp_path, check=True)
    assert store.read_record(t.trial_id)["status"] == "done"
    kept = json.loads((store.trials_dir / f"{t.trial_id}.failed-1").read_text())
    assert json.loads(kept["payload"])["failure_reason"] == "test"
    assert {p.name: p.stat().st_mtime_ns for p in store.trials_dir.glob("*.json")
            if p.stem != t.trial_id} == others
    assert "ran 1" in r.stdout + r.stderr


def test_health_series_of_records_become_dataset_variables(tmp_path):
    """A record's health series (solver.trial.run.HEALTH_COLUMNS) is collected as hs_* on
    dimension health_sample, NaN-padded to the longest, with its maxima as scalars; records
    without one (the synthetic model's, trials from before it) leave NaN."""
    from clogcampaign.collect import build_dataset
    text = ("name: hs\nseed: 4\ntrials: 2\nmodel: synthetic-logistic\n"
            "synthetic: {phi50: 0.12, width: 0.03}\ngrid: {phi: [0.1]}\n")
    camp = write_campaign(tmp_path, name="hs", text=text)
    spec, text = load_campaign(camp)
    st = Store(tmp_path / "s")
    st.create(text, "new")
    run_campaign(spec, text, st, progress=False)
    t0 = expand_trials(spec)[0]
    health = {"t": [0.1, 0.2, 0.25], "rho_dev_max": [0.01, 0.3, 1.2], "mach_max": [0.01, 0.02, 0.05],
              "overlap_max_d": [0.0, 0.01, 0.02], "mass_drift": [0.0, 1e-9, 2e-9],
              "particle_v_max": [0.05, 0.06, 0.4]}
    st.write_record(t0.trial_id, dict(st.read_record(t0.trial_id), health=health,
                                      rho_dev_max=1.2, particle_v_max=0.4))
    ds = build_dataset(spec, text, st)
    hs = ds["hs_rho_dev_max"].isel(phi=0)
    assert hs.dims == ("trial", "health_sample") and hs.shape == (2, 3)
    assert hs.sel(trial=t0.trial).values.tolist() == [0.01, 0.3, 1.2]
    assert np.isnan(hs.sel(trial=1 - t0.trial).values).all()
    assert ds["hs_t"].attrs["units"] == "s" and ds["hs_particle_v_max"].attrs["units"] == "m s-1"
    assert float(ds["rho_dev_max"].isel(phi=0).sel(trial=t0.trial)) == 1.2
    assert np.isnan(float(ds["mach_max"].isel(phi=0).sel(trial=t0.trial)))


def test_run_point_runs_only_that_points_trials_and_the_store_resumes_the_rest(tmp_path):
    """``clog run --point AXIS=VALUE``: only the trials of the matching grid points run, with the
    identities and seeds of the whole campaign, so a plain ``clog run`` later adds the rest; a
    value off the grid is one line naming --point, exit 2, and no store is made."""
    text = ("name: pt\nseed: 4\ntrials: 2\nmodel: synthetic-logistic\n"
            "synthetic: {phi50: 0.12, width: 0.03}\ngrid: {phi: [0.1, 0.2]}\n")
    camp = write_campaign(tmp_path, name="pt", text=text)
    bad = run_clog("run", str(camp), "--point", "phi=0.3", "--no-progress", cwd=tmp_path)
    assert bad.returncode == 2 and "--point" in bad.stderr and "0.1, 0.2" in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "runs" / "pt").exists()
    run_clog("run", str(camp), "--point", "phi=0.2", "--no-progress", cwd=tmp_path, check=True)
    store = Store(tmp_path / "runs" / "pt")
    planned = expand_trials(load_campaign(camp)[0])
    ran = {p.stem for p in store.trials_dir.glob("*.json")}
    assert ran == {t.trial_id for t in planned if t.point.params["phi"] == 0.2}
    first = {tid: store.read_record(tid) for tid in ran}
    run_clog("run", str(camp), "--no-progress", cwd=tmp_path, check=True)
    assert {p.stem for p in store.trials_dir.glob("*.json")} == {t.trial_id for t in planned}
    assert all(store.read_record(tid) == rec for tid, rec in first.items())


def test_a_comment_or_layout_change_is_the_same_campaign(tmp_path):
    """Annotating a campaign file (comments, blank lines, flow vs block style) does not make its
    store refuse to resume; a changed value still does, and the store keeps its original text."""
    from clogcampaign.errors import CampaignError
    text = "name: c\nseed: 11\ntrials: 2\ngrid:\n  phi: [0.2, 0.3]\n"
    st = Store(tmp_path / "s")
    st.create(text, st.check_campaign(text))
    annotated = "# why this campaign\nname: c   # the store's name\n\nseed: 11\ntrials: 2\ngrid:\n  phi:\n    - 0.2\n    - 0.3\n"
    assert st.check_campaign(annotated) == "same"
    with pytest.raises(CampaignError, match="different campaign"):
        st.check_campaign(annotated.replace("seed: 11", "seed: 12"))
    assert st.check_campaign(annotated.replace("seed: 11", "seed: 12"), force_new=True) == "replace"
    assert (tmp_path / "s" / "campaign.yaml").read_text() == text
