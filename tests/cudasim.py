"""Running tests/cudasim_cases.py in a child process under numba-cuda's simulator."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).parent


def have_numba_cuda() -> bool:
    import importlib.util
    return importlib.util.find_spec("numba_cuda") is not None


needs_numba_cuda = pytest.mark.skipif(not have_numba_cuda(),
                                      reason="the cuda extra (numba-cuda) is not installed")


def run_cases(*names, timeout=1800) -> dict:
    """{name: {"err", "seconds", ...}} of the named cases, run with NUMBA_ENABLE_CUDASIM=1."""
    env = dict(os.environ, NUMBA_ENABLE_CUDASIM="1", NUMBA_NUM_THREADS="1", PYTHONUNBUFFERED="1")
    root = str(HERE.parent)
    env["PYTHONPATH"] = os.pathsep.join([root] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    r = subprocess.run([sys.executable, str(HERE / "cudasim_cases.py"), *names], env=env,
                       capture_output=True, text=True, timeout=timeout, cwd=root)
    assert r.returncode == 0, r.stderr[-4000:]
    return json.loads(r.stdout.strip().splitlines()[-1])
