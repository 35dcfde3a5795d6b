"""The wall time of a trial's own loop, from a checkpointed state (no I/O: the caller reads the
bytes). What ``clog bench workers`` runs in each of its processes: the whole step as a campaign
runs it (LBM with PSM, mapping, DEM, injection, checks, arch census, progress), not a kernel.
"""
from __future__ import annotations

import time

from solver.trial.run import Trial


class _Stop(Exception):
    """Raised from the snapshot hook when the timed steps are done."""


class _TimedTrial(Trial):
    """The trial with its snapshot hook cut down to the step number and particle count: the
    timing reads the clock every step, so the hook must not build the fluid fields a snapshot
    has."""

    def _snapshot(self, fn):
        fn(self.step_no, int(self.system.state.alive.sum()))


class _LoadOnly:
    """The checkpoint protocol with a state to resume from and no saves."""

    every_seconds = float("inf")

    def __init__(self, blob: bytes):
        self.blob = blob

    def load(self) -> bytes:
        return self.blob

    def save(self, data: bytes) -> None:     # never due: every_seconds is infinite
        raise AssertionError("a timing run saves no checkpoint")


def time_trial_steps(scene, seed: int, blob: bytes, warm: int, steps: int) -> dict:
    """Resume the trial (``scene``, ``seed``) from the checkpoint ``blob``, run ``warm`` steps
    untimed (the compiled code loaded, the caches filled), then time ``steps`` steps.

    Returns ``step0`` (the checkpoint's step), ``steps``, ``seconds``, ``ms_per_step``,
    ``steps_per_s``, ``n_particles`` (at the end of the timed steps) and ``t_start``/``t_end``
    (``time.time()`` at the timed window's ends, so concurrent runs can be checked to overlap).
    ValueError when the trial ends (clog or stop D̄) before the timed steps are done; the
    ParameterError of a checkpoint of another scene or seed."""
    if warm < 0 or steps < 1:
        raise ValueError(f"warm must be ≥ 0 and steps ≥ 1 (got {warm}, {steps})")
    calls, marks = [0], {}

    def hook(step, n):
        calls[0] += 1
        if calls[0] == warm + 1:
            marks["a"] = (time.perf_counter(), time.time(), step)
        elif calls[0] == warm + steps + 1:
            marks["b"] = (time.perf_counter(), time.time(), step, n)
            raise _Stop

    try:
        _TimedTrial(scene, seed).run(checkpoint=_LoadOnly(blob), snapshot=(1, hook))
    except _Stop:
        pass
    if "b" not in marks:
        raise ValueError(f"the trial ended {calls[0]} steps after its checkpoint, before "
                         f"{warm} + {steps} steps: time fewer steps or an earlier checkpoint")
    (pa, wa, sa), (pb, wb, sb, n) = marks["a"], marks["b"]
    sec = pb - pa
    return {"step0": int(sa - warm - 1), "steps": int(sb - sa), "seconds": sec, "ms_per_step": 1e3 * sec / (sb - sa),
            "steps_per_s": (sb - sa) / sec, "n_particles": int(n), "t_start": wa, "t_end": wb}
