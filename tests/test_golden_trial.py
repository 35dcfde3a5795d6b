"""Golden fixed-seed trial: the whole coupled step (injection, PSM mapping and scatter, LBM with
PSM, gather, pressure-gradient force, DEM with Hertz + tangential history + Coulomb + DLVO pair and
wall forces, outlet removal, progress and clog detection) over a short trial, compared **bit for
bit** with a committed record (``tests/data/golden_trial.json``).

Purpose: a refactor that claims to leave the arithmetic unchanged must leave every bit of this
trial unchanged (floats compared by their exact hex form, the final populations and particle
state by SHA-256). A change that is meant to change the arithmetic must say so in its commit and
regenerate the record with ``python tests/test_golden_trial.py --regenerate`` — never to make a
refactor pass.

Single Numba thread (the DEM and the reductions are then order-deterministic). The trial runs in
a fresh interpreter with an empty Numba cache, so its code is always compiled in that process:
code loaded from Numba's cache was measured to differ from freshly compiled code in the last bits
(the same cold compile gives the same bits every time; docs/perf-notes.md), and a trial is
chaotic enough to carry a last-bit difference into D̄'s fifth digit over a few thousand steps.
"""
import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

GOLDEN = Path(__file__).with_name("data") / "golden_trial.json"

# narrow ridged cell (w/d 1.8) with wall and pair adhesion so that contacts, DLVO and sticking
# all occur within a few thousand steps; screening resolution keeps it a few seconds
SCENE = dict(w_d=1.8, phi=0.3, St=0.3, Ad_w=4.0, Ad_p=1.0, resolution=6, h_d=3.0, l_d=6.0,
             ridge_count=1, stop_D=8.0)
SEED = 20231


def _hex(x) -> str:
    return float(x).hex()


def _digest(arrays: dict) -> dict:
    out = {}
    for k in sorted(arrays):
        a = np.ascontiguousarray(arrays[k])
        out[k] = hashlib.sha256(a.tobytes()).hexdigest()[:32] + f"/{a.dtype}{list(a.shape)}"
    return out


def golden_record() -> dict:
    """Run the golden trial and return its bit-level fingerprint."""
    from solver.trial.run import Scene, Trial
    tr = Trial(Scene(**SCENE), SEED)
    r = tr.run()
    sysm = tr.system
    s = sysm.state
    live = np.flatnonzero(s.alive)
    series = {k: [_hex(v) for v in vals] for k, vals in sorted(r.series.items())}
    return {
        "status": r.status, "clogged": bool(r.clogged), "steps": int(r.steps),
        "n_injected": int(r.n_injected), "n_exits": int(r.n_exits),
        "n_present_end": int(r.n_present_end),
        "t_end": _hex(r.t_end), "D_end": _hex(r.D_end), "phi_achieved": _hex(r.phi_achieved),
        "exit_times": [_hex(t) for t in r.exit_times],
        "series": series,
        "state": _digest({"f": np.stack(sysm.fluid.f), "position": s.position[live],
                          "velocity": s.velocity[live], "omega": s.omega[live],
                          "hydro_force": sysm.hydro_force_si[live]}),
    }


pytestmark = pytest.mark.usefixtures("one_numba_thread")


_CHILD = r"""
import json, sys
sys.path.insert(0, sys.argv[1])
import numba
numba.set_num_threads(1)
from test_golden_trial import golden_record
print("GOLDEN" + json.dumps(golden_record()))
"""


def cold_golden_record(cache_dir) -> dict:
    """:func:`golden_record` in a fresh interpreter whose Numba cache is the empty ``cache_dir``."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir), NUMBA_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-c", _CHILD, str(Path(__file__).parent)], env=env,
                         capture_output=True, text=True, timeout=3600)
    assert out.returncode == 0, out.stderr[-2000:]
    line = next(ln for ln in out.stdout.splitlines() if ln.startswith("GOLDEN"))
    return json.loads(line[len("GOLDEN"):])


def test_golden_trial_is_bit_identical_to_the_committed_record(tmp_path):
    want = json.loads(GOLDEN.read_text())
    got = cold_golden_record(tmp_path / "numba-cache")
    # the scalar outcome first, so a failure names what moved
    for k in ("status", "clogged", "steps", "n_injected", "n_exits", "n_present_end", "t_end",
              "D_end", "phi_achieved"):
        assert got[k] == want[k], f"{k}: {got[k]} != golden {want[k]}"
    assert got["exit_times"] == want["exit_times"]
    assert got["series"] == want["series"]
    assert got["state"] == want["state"]


def test_golden_trial_exercises_the_whole_step():
    """The golden scene is only worth its name if it injects, contacts, sticks and exits."""
    want = json.loads(GOLDEN.read_text())
    assert want["status"] == "done"
    assert want["n_injected"] >= 10 and want["n_exits"] >= 1 and want["n_present_end"] >= 3


if __name__ == "__main__" and "--regenerate" in sys.argv:
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        GOLDEN.write_text(json.dumps(cold_golden_record(tmp), indent=1) + "\n")
    print(f"wrote {GOLDEN}")
