"""``clog status``: done / failed / running / pending per axis value, damaged trial records, and
(``--progress``) where each trial with a checkpoint has got to.

Read-only: a truncated or altered record is counted as ``corrupt`` and named (``clog run`` moves it
aside as ``trials/<id>.corrupt`` and reruns its trial), never silently counted as pending; records
moved aside earlier are listed too.
"""
from __future__ import annotations

import time
from collections import Counter

from .expand import trials as expand_trials
from .spec import AXIS_RANGES, CampaignSpec, grid_values
from .errors import CampaignError
from .store import CorruptRecord, Store


def trial_states(spec: CampaignSpec, store: Store) -> tuple[dict, list, list]:
    """({trial_id: state}, corrupt record paths, paths of records moved aside earlier).

    state: done, failed (from the record), corrupt (a record that fails its checksum), running
    (claimed by a live runner) or pending. Nothing in the store is changed.
    """
    all_trials = expand_trials(spec)
    present = {p.stem for p in store.trials_dir.glob("*.json")} if store.trials_dir.exists() else set()
    running = store.running()
    states, corrupt = {}, []
    for t in all_trials:
        state = "running" if t.trial_id in running else "pending"
        if t.trial_id in present:
            try:
                rec = store.read_record(t.trial_id)
            except CorruptRecord as exc:
                corrupt.append(exc.path)
                state = "corrupt"
            else:
                if rec is not None:
                    state = rec.get("status", "failed")
        states[t.trial_id] = state
    ids = set(states)
    moved = sorted(p for p in store.trials_dir.glob("*.corrupt") if p.stem in ids) \
        if store.trials_dir.exists() else []
    return states, corrupt, moved


def status_table(spec: CampaignSpec, store: Store) -> str:
    if spec.sampling.mode == "adaptive":
        from .adaptive_status import adaptive_status_table
        return adaptive_status_table(spec, store)
    all_trials = expand_trials(spec)
    states, corrupt, moved = trial_states(spec, store)
    counts: dict = {}
    total = Counter()
    for t in all_trials:
        state = states[t.trial_id]
        total[state] += 1
        for axis in spec.grid:
            counts.setdefault(axis, {}).setdefault(t.point.params[axis], Counter())[state] += 1
    states_shown = ("done", "failed", "running", "pending") + (("corrupt",) if corrupt else ())
    lines = [f"{spec.name}: " + ", ".join(f"{total[s]} {s}" for s in states_shown)
             + f" of {len(all_trials)}"]
    if total["done"] + total["failed"] == 0:
        lines[0] += " (no trial has finished yet: nothing to collect or analyse)"
    for axis in spec.grid:
        unit = AXIS_RANGES[axis][4]
        lines.append(f"  {axis} ({'dimensionless' if unit == '1' else unit}):")
        for value in grid_values(spec)[axis]:
            c = counts[axis][value]
            lines.append(f"    {value:<10g} " + "  ".join(f"{s} {c[s]:>4d}" for s in states_shown))
    if corrupt:
        lines.append(f"{len(corrupt)} corrupt trial record(s) (truncated or altered; `clog run` "
                     "moves them aside and reruns their trials):")
        lines += [f"  {p}" for p in corrupt]
    if moved:
        lines.append(f"{len(moved)} record(s) found corrupt earlier and moved aside (their trials "
                     "were or will be rerun):")
        lines += [f"  {p}" for p in moved]
    return "\n".join(lines)


def checkpointed_trials(store: Store) -> list:
    """The checkpoint files of ``store``: trials running now or interrupted (``clog run`` resumes
    an interrupted one from its checkpoint)."""
    d = store.checkpoints_dir
    return sorted(d.glob("*.ckpt")) if d.exists() else []


def _duration(seconds: float) -> str:
    if seconds >= 3600:
        return f"{seconds / 3600:.2g} h"
    return f"{seconds / 60:.2g} min" if seconds >= 120 else f"{seconds:.0f} s"


def remaining_text(g: dict, stop_D: float) -> str:
    """", about 2.1 h more to D̄ 200 at its rate so far (sooner if it clogs)" for a checkpoint's
    progress ``g``: the steps left at the trial's own steps per D̄ so far, times its wall seconds
    per step so far; "" when it has no steps or D̄ yet, or has reached stop D̄."""
    if g["step"] <= 0 or g["D"] <= 0 or g["D"] >= stop_D:
        return ""
    left = (stop_D - g["D"]) * g["step"] / g["D"] * g["wall_s"] / g["step"]
    return f", about {_duration(left)} more to D̄ {stop_D:g} at its rate so far (sooner if it clogs)"


def progress_lines(spec: CampaignSpec, store: Store, now: float | None = None) -> list[str]:
    """One line per trial with a checkpoint: running or interrupted, its point and index, and
    where it had got to at its last checkpoint (D̄ of stop D̄, exits, particles, steps, wall time
    and the wall seconds per step so far, and the wall time left to stop D̄ at those rates), read
    through the model. Nothing is changed."""
    from .models import get_model
    files = checkpointed_trials(store)
    if not files:
        return []
    reader = getattr(get_model(spec.model), "checkpoint_progress", None)
    planned = {t.trial_id: t for t in expand_trials(spec)} if spec.sampling.mode != "adaptive" else {}
    varying = [a for a, v in grid_values(spec).items() if len(v) > 1] or list(spec.grid)
    running = store.running()
    now = time.time() if now is None else now
    lines = [f"{len(files)} trial(s) with a checkpoint (where each had got to when it was written):"]
    for f in files:
        tid = f.stem
        t = planned.get(tid)
        who = (" ".join(f"{a}={t.point.params[a]:g}" for a in varying) + f" trial {t.trial}") if t \
            else f"trial {tid[:12]}…"
        state = "running" if tid in running else "interrupted (`clog run` resumes it from here)"
        age = now - f.stat().st_mtime
        if reader is None:
            lines.append(f"  {who}: {state}; checkpoint {age:.0f} s old (model {spec.model} has no reader)")
            continue
        try:
            g = reader(f)
        except CampaignError as exc:
            lines.append(f"  {who}: {state}; unreadable checkpoint ({exc.message})")
            continue
        per_step = f", {g['wall_s'] / g['step']:.3g} s/step" if g["step"] else ""
        per_step += remaining_text(g, spec.scene.stop_D)
        lines.append(f"  {who}: {state}; D̄ {g['D']:.1f} of {spec.scene.stop_D:g}, {g['exits']} exits, "
                     f"{g['injected']} injected, {g['present']} present ({g['moving']} moving), "
                     f"criterion {g['state']}; step {g['step']}, t {g['t'] * 1e3:.3g} ms, "
                     f"{g['wall_s']:.0f} s of wall time{per_step}; checkpoint {age:.0f} s old")
    return lines
