"""``clog status``: done / failed / running / pending per axis value."""
from __future__ import annotations

from collections import Counter

from .expand import trials as expand_trials
from .spec import CampaignSpec, grid_values
from .store import Store


def status_table(spec: CampaignSpec, store: Store) -> str:
    all_trials = expand_trials(spec)
    finished = store.finished([t.trial_id for t in all_trials])
    running = store.running()
    counts: dict = {}
    total = Counter()
    for t in all_trials:
        rec = finished.get(t.trial_id)
        state = rec.get("status", "failed") if rec else ("running" if t.trial_id in running else "pending")
        total[state] += 1
        for axis in spec.grid:
            counts.setdefault(axis, {}).setdefault(t.point.params[axis], Counter())[state] += 1
    states = ("done", "failed", "running", "pending")
    lines = [f"{spec.name}: " + ", ".join(f"{total[s]} {s}" for s in states) + f" of {len(all_trials)}"]
    if total["done"] + total["failed"] == 0:
        lines[0] += " (no trial has finished yet: nothing to collect or analyse)"
    for axis in spec.grid:
        lines.append(f"  {axis}:")
        for value in grid_values(spec)[axis]:
            c = counts[axis][value]
            lines.append(f"    {value:<10g} " + "  ".join(f"{s} {c[s]:>4d}" for s in states))
    return "\n".join(lines)
