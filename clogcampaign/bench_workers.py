"""``clog bench workers``: campaign throughput of one trial process with every core's thread
against one one-thread process per core, measured on the same checkpointed state of one of a
store's trials (docs/perf-notes.md, "Campaign throughput").

Each measurement runs in fresh processes (``NUMBA_NUM_THREADS`` set before Numba loads), resumes
the trial from the checkpoint, runs ``warm`` steps untimed and times ``steps`` steps of the
trial's whole loop (:func:`solver.trial.timing.time_trial_steps`). The rounds alternate
(1 × cores, cores × 1, 1 × cores) so a drift of the machine's load shows as a difference between
the two 1 × cores rounds. Throughput is steps per second summed over the processes that ran at
once; the concurrent processes' timed windows are reported with their overlap. Nothing in the
store is written.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from .errors import CampaignError

_RESULT = "RESULT "


def _planned(spec, trial_id: str):
    from .expand import trials
    for t in trials(spec):
        if t.trial_id == trial_id:
            return t
    raise CampaignError("--checkpoint", f"{trial_id[:12]}… is not a trial of campaign {spec.name}")


def checkpoint_of(store, checkpoint: str | None) -> Path:
    """The checkpoint file to time: ``checkpoint`` if given, else the store's first one."""
    if checkpoint is not None:
        p = Path(checkpoint)
        if not p.is_file():
            raise CampaignError("--checkpoint", f"{p} is not a file")
        return p
    found = sorted(store.checkpoints_dir.glob("*.ckpt")) if store.checkpoints_dir.exists() else []
    if not found:
        raise CampaignError("--checkpoint", f"{store.checkpoints_dir} holds no checkpoint: give "
                            "one with --checkpoint (a copy of a running trial's, named by its id)")
    return found[0]


def _child(store_dir: str, checkpoint: str, warm: int, steps: int) -> dict:
    """In a fresh process: time the checkpoint's trial (its id is the file's stem)."""
    from solver.trial.timing import time_trial_steps
    from .store import open_store
    from .models.lbm_dem import build_scene
    spec, _, _ = open_store(store_dir)
    t = _planned(spec, Path(checkpoint).stem)
    scene = build_scene(spec, t.point.params)
    out = time_trial_steps(scene, t.seed, Path(checkpoint).read_bytes(), warm, steps)
    import numba
    return {**out, "threads": int(numba.get_num_threads()), "pid": os.getpid()}


def _launch(store_dir, checkpoint, warm, steps, processes: int, threads: int) -> list[dict]:
    """``processes`` concurrent fresh processes of ``threads`` Numba threads each."""
    cmd = [sys.executable, "-m", "clogcampaign.bench_workers", str(store_dir), str(checkpoint),
           str(warm), str(steps)]
    env = {**os.environ, "NUMBA_NUM_THREADS": str(threads)}
    procs = [subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(processes)]
    out = []
    for p in procs:
        so, se = p.communicate()
        line = next((x for x in so.splitlines() if x.startswith(_RESULT)), None)
        if p.returncode or line is None:
            raise CampaignError("--checkpoint", f"a timing process failed: {(se.strip().splitlines() or ['?'])[-1]}")
        out.append(json.loads(line[len(_RESULT):]))
    return out


def run_workers_bench(store_dir, checkpoint: str | None = None, warm: int = 100, steps: int = 1000,
                      cores: int | None = None) -> list[dict]:
    """Rows per process and round (``kind="process"``), then one row per layout and one
    comparison (``kind="throughput"``: steps/s summed over the concurrent processes, mean of the
    layout's rounds; ``ratio_vs_1x`` = the layout's throughput / that of one process with
    ``cores`` threads)."""
    from .store import open_store
    spec, _, st = open_store(store_dir)
    if spec.model != "lbm-dem":
        raise CampaignError("model", f"clog bench workers times the lbm-dem model, not {spec.model}")
    ck = checkpoint_of(st, checkpoint)
    _planned(spec, ck.stem)
    cores = int(cores or os.cpu_count() or 1)
    layouts = [(1, cores), (cores, 1), (1, cores)] if cores > 1 else [(1, 1)]
    rows = []
    for rnd, (n, k) in enumerate(layouts, 1):
        res = _launch(store_dir, ck, warm, steps, n, k)
        start, end = max(r["t_start"] for r in res), min(r["t_end"] for r in res)
        span = max(r["t_end"] for r in res) - min(r["t_start"] for r in res)
        overlap = max(0.0, end - start) / span if span > 0 else 1.0
        for r in res:
            rows.append({"kind": "process", "round": rnd, "layout": f"{n} × {k}", "threads": r["threads"],
                         "step0": r["step0"], "steps": r["steps"], "ms_per_step": r["ms_per_step"],
                         "steps_per_s": r["steps_per_s"], "n_particles": r["n_particles"],
                         "window_overlap": overlap})
    tput = {}
    for rnd in sorted({r["round"] for r in rows}):
        rr = [r for r in rows if r["round"] == rnd]
        tput.setdefault(rr[0]["layout"], []).append(sum(r["steps_per_s"] for r in rr))
    base = tput[f"1 × {cores}"]
    base_mean = sum(base) / len(base)
    for lay, v in tput.items():
        rows.append({"kind": "throughput", "layout": lay, "rounds": len(v),
                     "steps_per_s": sum(v) / len(v), "spread": (max(v) - min(v)) / (sum(v) / len(v)),
                     "ratio_vs_1x": (sum(v) / len(v)) / base_mean, "checkpoint": ck.name[:12]})
    return rows


if __name__ == "__main__":
    a = sys.argv[1:]
    print(_RESULT + json.dumps(_child(a[0], a[1], int(a[2]), int(a[3]))), flush=True)
