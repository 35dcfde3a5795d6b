"""``clog status`` of an adaptive campaign: per combination its rounds, where it stands, and the
current φ̄5/φ̄95 with their 95 % CI widths (the fit of the finished trials, as the stop rule
computes it). Read-only: a corrupt record is named, not moved."""
from __future__ import annotations

import math

from .sampling import STOP_N_BOOT, RecordLookup, _fit, campaign_states, ci_widths
from .spec import CampaignSpec, dims
from .store import Store


def _num(v: float) -> str:
    return "open" if math.isinf(v) else "—" if math.isnan(v) else f"{v:.3g}"


def _estimate(name: str, fit: dict, i: int) -> str:
    w = ci_widths(fit)[i]
    return (f"{name} {_num(float(fit['phiP'][i]))} [{_num(float(fit['lo'][i]))}, "
            f"{_num(float(fit['hi'][i]))}] width {_num(w)}")


def adaptive_status_table(spec: CampaignSpec, store: Store) -> str:
    lookup = RecordLookup(store, move=False)
    states = campaign_states(spec, lookup)
    running = store.running()
    sm = spec.sampling
    total = {"done": 0, "failed": 0, "running": 0, "pending": 0}
    body = []
    for s in states:
        planned = s.planned()
        for t in planned:
            rec = s.records.get(t.trial_id)
            key = (rec.get("status", "failed") if rec is not None
                   else "running" if t.trial_id in running else "pending")
            total["done" if key == "done" else key if key in total else "failed"] += 1
        label = ", ".join(f"{a}={s.comb.params[a]:g}" for g in dims(spec) for a in g) or "all"
        finished = sum(t.trial_id in s.records for t in planned)
        where = {"budget": "stopped: budget spent", "target": "stopped: target width reached",
                 "": "running"}[s.stopped]
        body.append(f"  {label}: round {len(s.rounds)} of ≤ {math.ceil(sm.budget / sm.batch)} "
                    f"({s.complete_rounds} complete), {finished} of {sm.budget} trials finished; {where}")
        x, y = s.outcomes()
        fit = s.fit if s.fit is not None else (
            _fit(spec, s.comb, x, y, max(s.complete_rounds - 1, 0)) if x.size else None)
        if fit is None:
            body.append("    no finished trial yet")
        elif fit["censored"] != "none":
            body.append(f"    no φ̄5/φ̄95 yet ({fit['censored'].replace('_', ' ')}: "
                        f"{fit['n_clogged']} of {fit['n_trials']} clogged)")
        else:
            body.append("    " + _estimate("φ̄5", fit, 0) + "; " + _estimate("φ̄95", fit, 1))
        for r in s.rounds:
            body.append(f"    round {r.index} ({r.rule}): φ̄ " + " ".join(f"{p:g}" for p in r.phis))
    head = (f"{spec.name}: adaptive φ̄ sampling, budget {sm.budget} per combination in rounds of "
            f"{sm.batch}" + (f", target CI width {sm.target_width:g}" if sm.target_width else "")
            + "; " + ", ".join(f"{total[k]} {k}" for k in total))
    lines = [head] + body
    lines.append(f"(φ̄_P [95 % CI]: BCa bootstrap, {STOP_N_BOOT} resamples, of the finished trials; "
                 "open: beyond every tested φ̄)")
    if lookup.corrupt:
        lines.append(f"{len(lookup.corrupt)} corrupt trial record(s) (`clog run` moves them aside "
                     "and reruns their trials):")
        lines += [f"  {p}" for p in lookup.corrupt]
    return "\n".join(lines)
