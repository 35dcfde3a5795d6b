"""``clog status``: done / failed / running / pending per axis value, and damaged trial records.

Read-only: a truncated or altered record is counted as ``corrupt`` and named (``clog run`` moves it
aside as ``trials/<id>.corrupt`` and reruns its trial), never silently counted as pending; records
moved aside earlier are listed too.
"""
from __future__ import annotations

from collections import Counter

from .expand import trials as expand_trials
from .spec import AXIS_RANGES, CampaignSpec, grid_values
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
