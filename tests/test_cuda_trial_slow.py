"""`clog trial FILE --point ... --backend cuda` end to end under numba-cuda's simulator: a few
hundred coupled steps (injection, PSM mapping and gather on the device, host DEM, health checks,
clog detection) on a tiny custom scene (d/δx 4, h/d 2, l/d 4: 9 × 8 × 16 nodes) give the CPU
backend's trial: the same steps, injections and exits, and D̄ to 1e-9. Slow (make verify): the
simulator runs each device thread as Python."""
import json
import os
import subprocess
import sys

import pytest

from campaign_helpers import clog_cmd, write_campaign
from cudasim import needs_numba_cuda

TINY = """\
name: tiny-cuda
seed: 5
trials: 1
scene:
  resolution: 4
  h_d: 2
  l_d: 4
  ridge:
    count: 1
  stop_D: 2.5
  fidelity: custom
grid:
  w_d: 1.8
  phi: [0.2, 0.3]
  St: 0.3
"""


def _trial(tmp_path, backend, env_extra):
    f = write_campaign(tmp_path, "tiny-cuda", text=TINY)
    out = tmp_path / f"{backend}.json"
    env = dict(os.environ, NUMBA_NUM_THREADS="1", **env_extra)
    r = subprocess.run(clog_cmd("trial", str(f), "--point", "phi=0.3", "--backend", backend,
                                "--json", str(out)), cwd=tmp_path, env=env, capture_output=True,
                       text=True, timeout=5400)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(out.read_text())


@pytest.mark.slow
@needs_numba_cuda
def test_clog_trial_backend_cuda_equals_cpu_under_the_simulator(tmp_path):
    cpu = _trial(tmp_path, "cpu", {})
    gpu = _trial(tmp_path, "cuda", {"NUMBA_ENABLE_CUDASIM": "1"})
    assert gpu["scene"]["backend"] == "cuda" and cpu["scene"]["backend"] == "cpu"
    assert gpu["status"] == cpu["status"] == "done"
    assert cpu["steps"] >= 200
    for k in ("steps", "n_injected", "n_exits", "n_present_end", "clogged"):
        assert gpu[k] == cpu[k], k
    assert gpu["D_end"] == pytest.approx(cpu["D_end"], rel=1e-9)
    assert gpu["phi_achieved"] == pytest.approx(cpu["phi_achieved"], rel=1e-9)


@pytest.mark.slow
@needs_numba_cuda
@pytest.mark.parametrize("which", ["lbm", "trial"])
def test_clog_bench_backend_cuda_quick_runs_under_the_simulator(tmp_path, which):
    out = tmp_path / "bench.json"
    env = dict(os.environ, NUMBA_NUM_THREADS="1", NUMBA_ENABLE_CUDASIM="1")
    r = subprocess.run(clog_cmd("bench", which, "--backend", "cuda", "--quick", "--json", str(out)),
                       cwd=tmp_path, env=env, capture_output=True, text=True, timeout=3600)
    assert r.returncode == 0, r.stderr[-3000:]
    rows = json.loads(out.read_text())
    assert {row["precision"] for row in rows} >= {"f32", "f64"} or \
        {row["precision"] for row in rows} >= {"float32", "float64"}
    assert all(row["simulated"] for row in rows)
    key = "ratio_roofline" if which == "lbm" else "ratio_coupled_over_bare"
    assert all(row[key] > 0 for row in rows)
