"""The CUDA backend's kernels compile for a device: every kernel, with the argument types the
backend launches it with, to PTX for compute capability 9.0 (H100) through NVVM, then assembled
by ptxas for sm_90 (register use). No GPU or driver is needed, only the toolkit wheels of the
cuda extra (numba-cuda[cu12]); tests/cuda_ptx_child.py does the work in a child process, as
numba-cuda must be imported without NUMBA_ENABLE_CUDASIM."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from cudasim import needs_numba_cuda

HERE = Path(__file__).parent

#: every kernel of the backend (solver/lbm/cuda_kernels.py, solver/coupling/cuda_map.py)
KERNELS = {"aa_even", "aa_odd", "ghost_copy", "copy", "map_eps", "map_finish", "gather", "clear"}

pytestmark = needs_numba_cuda


@pytest.fixture(scope="module")
def compiled():
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_ENABLE_CUDASIM"}
    env.update(NUMBA_NUM_THREADS="1", PYTHONUNBUFFERED="1")
    root = str(HERE.parent)
    env["PYTHONPATH"] = os.pathsep.join([root] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    r = subprocess.run([sys.executable, str(HERE / "cuda_ptx_child.py")], env=env, capture_output=True,
                       text=True, timeout=900, cwd=root)
    assert r.returncode == 0, r.stderr[-4000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    if "skip" in out:
        pytest.skip(out["skip"])
    return out


def test_every_kernel_compiles_to_ptx_for_sm90(compiled):
    rows = compiled["kernels"]
    errors = [f"{r['kernel']}({r['sig']}): {r['error']}" for r in rows if "error" in r]
    assert not errors, "\n".join(errors)
    assert {r["kernel"] for r in rows} == KERNELS
    # f32 and f64 populations: the stream-collide and ghost-link kernels each in both precisions
    for k in ("aa_even", "aa_odd", "ghost_copy"):
        assert sorted(r["sig"][:len("array(float32")] for r in rows if r["kernel"] == k) == \
            ["array(float32", "array(float64"], k
    for r in rows:
        assert r["ptx_chars"] > 1000 and r["target"], r
        assert r["entry"] is not None and r["kernel"] in r["entry"], r


def test_ptxas_assembles_every_kernel(compiled):
    """ptxas (from the nvidia-cuda-nvcc wheel) assembles each PTX for sm_90: register use, no spills."""
    if compiled["ptxas"] is None:
        pytest.skip("ptxas not found (the nvidia-cuda-nvcc wheel of numba-cuda[cu12] ships it)")
    for r in compiled["kernels"]:
        if "error" in r:          # reported by the test above
            continue
        assert r["registers"] is not None and 0 < r["registers"] <= 255, r
        assert r["spill_bytes"] == 0, r
    print({f"{r['kernel']} {r['sig'][6:13]}": r.get("registers") for r in compiled["kernels"]})
