"""Adaptive φ̄ sampling on the synthetic-logistic model: each round's φ̄ depend only on the
campaign, its seed and the outcomes of earlier rounds — the same sequence and records with 1 or 2
workers, after a kill -9 and resume, and with bracketing under separation and the stop rules."""
from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import xarray as xr

from campaign_helpers import clog_cmd, run_clog
from clogcampaign.collect import collect
from clogcampaign.runner import run_campaign
from clogcampaign.sampling import RecordLookup, campaign_states
from clogcampaign.spec import load_campaign, parse_campaign
from clogcampaign.store import Store

ADAPTIVE = """\
name: {name}
seed: 3
model: synthetic-logistic
synthetic: {{phi50: 0.12, width: {width}, cost_seconds: {cost}}}
sampling: {{mode: adaptive, budget: {budget}, batch: {batch}, phi: {{start: 0.01, stop: 0.3}}{extra}}}
grid:
  w_d: [1.8, 2.4]
"""


def _campaign(d: Path, name="ad", width=0.025, cost=0.0, budget=30, batch=10, extra="") -> Path:
    p = d / f"{name}.yaml"
    p.write_text(ADAPTIVE.format(name=name, width=width, cost=cost, budget=budget, batch=batch,
                                 extra=extra))
    return p


def _run(camp: Path, store: Path, workers=1, max_trials=None):
    spec, text = load_campaign(camp)
    st = Store(store)
    st.create(text, st.check_campaign(text))
    summary = run_campaign(spec, text, st, workers=workers, progress=False, max_trials=max_trials)
    return spec, st, summary


def _sequence(spec, st):
    """Per combination: [(rule, [φ̄ ...]) per round]; and {trial_id: (φ̄, clogged, seed)}."""
    states = campaign_states(spec, RecordLookup(st, move=False))
    seq = [[(r.rule, r.phis) for r in s.rounds] for s in states]
    recs = {}
    for s in states:
        for tid, rec in s.records.items():
            recs[tid] = (rec["params"]["phi"], rec["clogged"], rec["seed"], rec["trial"])
    return seq, recs, states


def test_one_and_two_workers_give_the_same_phi_sequence_and_records(tmp_path):
    camp = _campaign(tmp_path)
    spec, st1, s1 = _run(camp, tmp_path / "w1", workers=1)
    _, st2, s2 = _run(camp, tmp_path / "w2", workers=2)
    seq1, rec1, states = _sequence(spec, st1)
    seq2, rec2, _ = _sequence(spec, st2)
    assert s1.done == s2.done == 2 * 30
    assert seq1 == seq2 and rec1 == rec2
    assert all(s.stopped == "budget" and len(s.rounds) == 3 for s in states)
    # the rounds after the first are chosen, not the starting spread again
    assert all(s.rounds[1].phis != s.rounds[0].phis for s in states)
    # the dataset keeps the schema: φ̄ = the values run, analysis.fit fits it unchanged
    ds = collect(spec, camp.read_text(), st1)
    ran = sorted({p for s in seq1 for _, phis in s for p in phis})
    assert list(ds["phi"].values) == ran and ds["clogged"].dims == ("w_d", "phi", "trial")
    assert int((ds["status"] == "done").sum()) == 60
    assert set(np.unique(ds["status"].values.astype(str))) <= {"done", "unused"}
    from analysis.fit import fit_dataset
    fits = fit_dataset(ds, n_boot=50)
    assert np.all(np.isfinite(fits["phi5"].values)) and np.all(fits["n_trials"].values == 30)


def test_partial_runs_resume_to_the_same_sequence(tmp_path):
    camp = _campaign(tmp_path, budget=12, batch=4)
    spec, ref, _ = _run(camp, tmp_path / "whole")
    store = tmp_path / "parts"
    for _ in range(8):                        # 5 trials per invocation: rounds cut mid-way
        *_, summary = _run(camp, store, max_trials=5)
        if summary.ran == 0:
            break
    assert _sequence(spec, Store(store))[:2] == _sequence(spec, ref)[:2]


def test_kill_9_and_resume_gives_the_same_sequence(tmp_path):
    camp = _campaign(tmp_path, cost=0.05, budget=16, batch=4)
    store = tmp_path / "killed"
    kills = 0
    for target in (3, 10, 21):
        p = subprocess.Popen(clog_cmd("run", str(camp), "--store", str(store), "--workers", "2",
                                      "--no-progress"), cwd=tmp_path, start_new_session=True,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.time() + 60
        while p.poll() is None and time.time() < deadline:
            n = len(list((store / "trials").glob("*.json"))) if (store / "trials").exists() else 0
            if n >= target:
                break
            time.sleep(0.02)
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            kills += 1
        p.wait()
    assert kills >= 2, "the run finished before it could be killed"
    run_clog("run", str(camp), "--store", str(store), "--no-progress", cwd=tmp_path, check=True)
    spec, clean, _ = _run(camp, tmp_path / "clean", workers=2)
    got, want = _sequence(spec, Store(store)), _sequence(spec, clean)
    assert got[:2] == want[:2]
    assert len(list((store / "trials").glob("*.json"))) == 2 * 16


def test_separation_is_bracketed_down_to_the_transition(tmp_path):
    # a near-step (s = 0.001): every round is separated; bisection closes in on φ̄50 = 0.12
    camp = _campaign(tmp_path, width=0.001, budget=24, batch=4)
    spec, st, _ = _run(camp, tmp_path / "s")
    seq, _, states = _sequence(spec, st)
    for s in states:
        rules = [r.rule for r in s.rounds]
        assert rules[0] == "start" and "bisect-gap" in rules, rules
        x, y = s.outcomes()
        gap = (x[~y].max(), x[y].min())                # largest non-clogged, smallest clogged φ̄
        assert 0.11 - 1e-9 <= gap[0] <= gap[1] <= 0.13 + 1e-9, gap
        assert all(min(r.phis) >= 0.01 and max(r.phis) <= 0.3 for r in s.rounds)


def test_stop_at_target_width_and_budget_trims_the_last_round(tmp_path):
    camp = _campaign(tmp_path, budget=60, batch=10, extra=", target_width: 0.2")
    spec, st, summary = _run(camp, tmp_path / "t")
    _, _, states = _sequence(spec, st)
    for s in states:
        assert s.stopped == "target" and len(s.rounds) < 6
        assert max(s.fit["hi"] - s.fit["lo"]) <= 0.2
    assert summary.done == summary.total == sum(len(s.planned()) for s in states) < 2 * 60
    camp = _campaign(tmp_path, name="trim", budget=25, batch=10)
    spec, st, _ = _run(camp, tmp_path / "b")
    _, _, states = _sequence(spec, st)
    assert all([len(r.trials) for r in s.rounds] == [10, 10, 5] for s in states)


def test_retry_failed_is_refused_for_adaptive_campaigns(tmp_path):
    camp = _campaign(tmp_path)
    r = run_clog("run", str(camp), "--retry-failed", "--no-progress", cwd=tmp_path)
    assert r.returncode == 2 and "--retry-failed" in r.stderr and not (tmp_path / "runs").exists()


def test_status_shows_rounds_estimates_and_widths(tmp_path):
    from click.testing import CliRunner
    from clogcampaign.cli import main
    camp = _campaign(tmp_path, budget=20, batch=10)

    def status():
        out = CliRunner().invoke(main, ["status", str(tmp_path / "st")])
        assert out.exit_code == 0, out.output
        return out.output

    _run(camp, tmp_path / "st", max_trials=15)     # round 0 of w_d=1.8, half of w_d=2.4's
    text = status()
    assert "adaptive φ̄ sampling, budget 20 per combination in rounds of 10" in text
    assert "15 done, 0 failed, 0 running, 15 pending" in text
    assert "w_d=1.8: round 2 of ≤ 2 (1 complete), 10 of 20 trials finished; running" in text
    assert "w_d=2.4: round 1 of ≤ 2 (0 complete), 5 of 20 trials finished; running" in text
    assert text.count("round 0 (start): φ̄ 0.01 0.04 0.07 0.11 0.14 0.17 0.2 0.24 0.27 0.3") == 2
    _run(camp, tmp_path / "st")
    text = status()
    assert "40 done, 0 failed, 0 running, 0 pending" in text
    assert text.count("(2 complete), 20 of 20 trials finished; stopped: budget spent") == 2
    assert text.count("φ̄5 ") == 2 and text.count("width ") == 4


def test_plan_and_plan_power_of_an_adaptive_campaign(tmp_path):
    from click.testing import CliRunner
    from clogcampaign.cli import main
    camp = _campaign(tmp_path, budget=20, batch=10)
    out = CliRunner().invoke(main, ["plan", str(camp)])
    assert out.exit_code == 0, out.output
    assert "sampling: adaptive: 20 trials per combination in rounds of 10" in out.output
    assert "trials: at most 40" in out.output and " phi " in out.output
    out = CliRunner().invoke(main, ["plan", str(camp), "--power", "--n-rep", "10",
                                    "--json", str(tmp_path / "p.json")])
    assert out.exit_code == 0, out.output
    lines = out.output.splitlines()
    assert any(l.startswith("  grid     (2 φ̄ × 10 trials") for l in lines), out.output
    assert any(l.startswith("  adaptive (φ̄ from 0.01–0.3) → φ̄5 ± ") for l in lines), out.output
    import json
    case = json.loads((tmp_path / "p.json").read_text())["cases"][0]
    assert case["n_trials"] == 20 and case["grid"]["n_rep"] == case["adaptive"]["n_rep"] == 10
    assert not (tmp_path / "runs").exists()
