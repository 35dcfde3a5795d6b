"""`clog run --executor dask --slurm JSON` on a real SLURM scheduler (`make test-slurm` starts a
single-node cluster with tools/slurm-local.sh): same dataset as a local run, trial for trial; a
worker job cancelled with scancel mid-run, and a driver killed with SIGKILL and restarted, end
with every trial recorded once and the same dataset.

Marked ``slurm`` (not in `make test`); skipped unless the test cluster answers."""
from __future__ import annotations

import getpass
import json
import os
import re
import signal
import subprocess
import time
from pathlib import Path

import pytest
import xarray as xr

from campaign_helpers import TINY_LBM, clog_cmd, run_clog, write_campaign

pytestmark = pytest.mark.slurm

CLUSTER = "clogcampaign-test"   # tools/slurm-local.sh; the tests submit to no other cluster
OUTCOMES = ["clogged", "status", "t_clog", "D_clog", "D_end", "seed", "trial_id", "ts_exits"]



def _scontrol_cluster() -> str | None:
    try:
        out = subprocess.run(["scontrol", "show", "config"], capture_output=True, text=True,
                             timeout=20)
    except (OSError, subprocess.TimeoutExpired):
        return None
    m = re.search(r"^ClusterName\s*=\s*(\S+)", out.stdout, re.M)
    return m.group(1) if m and out.returncode == 0 else None


@pytest.fixture(scope="module")
def slurm():
    pytest.importorskip("dask_jobqueue")
    name = _scontrol_cluster()
    if name is None:
        pytest.skip("no SLURM controller answers (scontrol show config); `make test-slurm` starts one")
    if name != CLUSTER:
        pytest.skip(f"the SLURM cluster here is {name!r}, not the test cluster {CLUSTER!r}: "
                    "these tests submit jobs only to the one tools/slurm-local.sh starts")
    yield
    subprocess.run(["scancel", f"--user={getpass.getuser()}"], capture_output=True)


def _jobs_json(tmp_path: Path, jobs=2) -> str:
    """The README's example options (tests/test_slurm_options.py checks they are the same)."""
    return json.dumps({"jobs": jobs, "queue": "debug", "cores": 1, "memory": "1GB",
                       "walltime": "00:15:00", "job_extra_directives": ["--comment=clog"],
                       "interface": "lo", "log_directory": str(tmp_path / "slurm-logs"),
                       "local_directory": str(tmp_path / "dask-scratch")})


def _slurm_run(camp, store, tmp_path, jobs=2, **kw):
    return subprocess.Popen(clog_cmd("run", str(camp), "--store", str(store), "--executor", "dask",
                                     "--slurm", _jobs_json(tmp_path, jobs), "--no-progress"),
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, **kw)


def _outcomes(store: Path) -> xr.Dataset:
    with xr.open_dataset(store / "dataset.nc") as ds:
        out = ds[OUTCOMES].load()
    out.attrs = {}
    return out


def _local(camp, tmp_path, name="local") -> xr.Dataset:
    run_clog("run", str(camp), "--store", str(tmp_path / name), "--no-progress", cwd=tmp_path,
             check=True, timeout=600)
    return _outcomes(tmp_path / name)


def _ran(stdout: str) -> int:
    return int(stdout.split("ran ")[1].split(";")[0])


def _records(store: Path) -> int:
    return len(list((store / "trials").glob("*.json"))) if (store / "trials").exists() else 0


def _wait_records(store: Path, n: int, proc, timeout=300):
    deadline = time.time() + timeout
    while _records(store) < n and proc.poll() is None and time.time() < deadline:
        time.sleep(0.2)
    assert _records(store) >= n, f"only {_records(store)} records after {timeout} s"


def _our_jobs() -> list[str]:
    out = subprocess.run(["squeue", "-h", "-o", "%i %T"], capture_output=True, text=True, check=True)
    return [line.split()[0] for line in out.stdout.splitlines() if line.split()[1] == "RUNNING"]


def test_synthetic_campaign_on_slurm_equals_the_local_run(slurm, tmp_path):
    camp = write_campaign(tmp_path, trials=2, cost=0.2)
    p = _slurm_run(camp, tmp_path / "slurm", tmp_path)
    out, err = p.communicate(timeout=600)
    assert p.returncode == 0, err[-2000:]
    assert _ran(out) == 32
    xr.testing.assert_identical(_outcomes(tmp_path / "slurm"), _local(camp, tmp_path))
    assert list((tmp_path / "slurm-logs").glob("*.err")), "the worker jobs wrote no SLURM logs"


def test_tiny_lbm_dem_campaign_on_slurm_equals_the_local_run(slurm, tmp_path, monkeypatch):
    """Two real LBM-DEM trials (screening tier, reduced scene, D̄ = 0.25). Both runs load the
    solver's kernels from the same Numba cache (warmed by a first local run: a kernel compiled in
    a process and the same one loaded from the cache can differ in the last bit) and run them on
    one Numba thread (the SLURM jobs inherit the environment)."""
    monkeypatch.setenv("NUMBA_NUM_THREADS", "1")
    camp = write_campaign(tmp_path, text=TINY_LBM.format(trials=2))
    _local(camp, tmp_path, "warm")
    ref = _local(camp, tmp_path)
    p = _slurm_run(camp, tmp_path / "slurm", tmp_path, jobs=1)
    out, err = p.communicate(timeout=600)
    assert p.returncode == 0, err[-2000:]
    got = _outcomes(tmp_path / "slurm")
    assert (got["status"] == "done").all(), got["status"].values
    xr.testing.assert_identical(got, ref)


def test_scancelled_worker_job_is_resumed_without_duplicate_or_lost_trial(slurm, tmp_path):
    camp = write_campaign(tmp_path, trials=1, cost=3.0)       # 16 trials of 3 s on 2 jobs
    store = tmp_path / "slurm"
    p = _slurm_run(camp, store, tmp_path)
    _wait_records(store, 2, p)
    jobs = _our_jobs()
    assert jobs, "no running worker job to cancel"
    subprocess.run(["scancel", jobs[0]], check=True)
    out, err = p.communicate(timeout=600)
    assert p.returncode == 0, err[-2000:]
    assert _ran(out) == 16, out             # each trial's record written once, by this run
    assert _records(store) == 16 and not list((store / "claims").glob("*.claim"))
    xr.testing.assert_identical(_outcomes(store), _local(camp, tmp_path))


def test_killed_driver_restarted_resumes(slurm, tmp_path):
    camp = write_campaign(tmp_path, trials=1, cost=1.0)
    store = tmp_path / "slurm"
    p = _slurm_run(camp, store, tmp_path, start_new_session=True)
    _wait_records(store, 3, p)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    before = _records(store)
    assert before < 16, "the run finished before it could be killed"
    # its worker jobs stay in the queue until they notice the scheduler is gone; the restarted
    # driver submits its own and retakes the claims of the dead one
    p = _slurm_run(camp, store, tmp_path)
    out, err = p.communicate(timeout=600)
    assert p.returncode == 0, err[-2000:]
    assert _ran(out) == 16 - before, out
    assert _records(store) == 16 and not list((store / "claims").glob("*.claim"))
    xr.testing.assert_identical(_outcomes(store), _local(camp, tmp_path))
