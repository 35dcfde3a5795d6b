"""End to end on a synthetic campaign: run → analyze → report, and plan --power."""
from __future__ import annotations

import xarray as xr

from campaign_helpers import run_clog, write_campaign

ONE = """\
name: one
seed: 3
trials: 6
model: synthetic-logistic
synthetic: {phi50: 0.12, width: 0.03}
grid:
  phi: {start: 0.02, stop: 0.26, step: 0.03}
"""


def test_run_analyze_report_single_combination(tmp_path):
    camp = write_campaign(tmp_path, name="one", text=ONE)
    run_clog("run", str(camp), "--no-progress", cwd=tmp_path, check=True)
    store = tmp_path / "runs" / "one"
    r = run_clog("analyze", str(store), "--n-boot", "200", cwd=tmp_path, check=True)
    fits = xr.open_dataset(store / "fits.nc")
    # truth φ̄5 = 0.12 − 0.03 ln 19 = 0.0317; with 54 trials the 95 % CI must be a real interval
    assert float(fits["phi5_lo"]) < float(fits["phi5"]) < float(fits["phi5_hi"])
    assert fits.attrs.get("synthetic") == "yes"
    assert (store / "fits.csv").read_text().count("\n") >= 2
    r = run_clog("report", str(store), cwd=tmp_path, check=True)
    html = (store / "report" / "index.html").read_text()
    assert "SYNTHETIC" in html and "data:image/png;base64," in html
    assert "http://" not in html and "https://" not in html


def test_analyze_without_dataset_is_a_one_line_error(tmp_path):
    camp = write_campaign(tmp_path, name="one", text=ONE)
    (tmp_path / "empty").mkdir()
    r = run_clog("analyze", str(tmp_path / "empty"), cwd=tmp_path)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "dataset.nc" in r.stderr


def test_plan_power(tmp_path):
    camp = write_campaign(tmp_path, name="one", text=ONE)
    r = run_clog("plan", str(camp), "--power", cwd=tmp_path, check=True, timeout=300)
    lines = r.stdout.strip().splitlines()
    assert len(lines) >= 4  # header + trials-per-φ̄ rows 6, 10, 20, 40
    r = run_clog("plan", str(camp), "--power", "--width", "-1", cwd=tmp_path)
    assert r.returncode == 2 and "--width" in r.stderr


def test_clog_trial_reproduces_the_campaign_trial(tmp_path):
    camp = write_campaign(tmp_path, name="one", text=ONE)
    run_clog("run", str(camp), "--no-progress", cwd=tmp_path, check=True)
    ds = xr.open_dataset(tmp_path / "runs" / "one" / "dataset.nc")
    r = run_clog("trial", str(camp), "--point", "phi=0.11", "--trial", "4", "--json", "t.json",
                 cwd=tmp_path, check=True)
    import json
    rec = json.loads((tmp_path / "t.json").read_text())
    sel = ds.sel(phi=0.11, trial=4)
    assert rec["clogged"] == bool(sel["clogged"]) and rec["D_end"] == float(sel["D_end"])
    r = run_clog("trial", str(camp), "--point", "phi=0.12", cwd=tmp_path)
    assert r.returncode == 2 and "not a grid value" in r.stderr


PLANNING = """\
name: planning
seed: 7
trials: 4
model: synthetic-logistic
synthetic:
  phi50: {by: w_d, x: [1.2, 2.4], y: [0.14, 0.26]}
  width: 0.03
grid:
  w_d: [1.2, 2.4]
  phi: {start: 0.04, stop: 0.32, step: 0.04}
"""

DEMO_LIKE = """\
name: real
seed: 1
trials: 3
scene: {h_d: 6, l_d: 12, ridge: {count: 3}, stop_D: 50, fidelity: screening}
grid:
  w_d: 1.8
  phi: [0.12, 0.24, 0.36]
  St: 0.3
"""


def test_plan_power_uses_the_campaigns_synthetic_block_and_writes_json(tmp_path):
    import json
    camp = write_campaign(tmp_path, name="planning", text=PLANNING)
    r = run_clog("plan", str(camp), "--power", "--n-rep", "10", "--json", "p.json",
                 cwd=tmp_path, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    out = r.stdout
    assert "w_d=1.2: φ̄50 0.14, s 0.03" in out and "w_d=2.4: φ̄50 0.26, s 0.03" in out
    assert " 10 trials per φ̄ (80 trials) → φ̄5 ±" in out and "SYNTHETIC" in out
    assert "e+" not in out                     # no raw 1e15 widths
    data = json.loads((tmp_path / "p.json").read_text())
    assert [c["label"] for c in data["cases"]] == ["w_d=1.2", "w_d=2.4"]
    assert [row["trials_per_phi"] for row in data["cases"][0]["rows"]] == [4, 10, 20, 40]
    assert {"phi5_ci_width_median", "phi95_frac_unbounded", "true_phi95_flag"} <= \
        set(data["cases"][0]["rows"][0])


def test_plan_power_flags_unbounded_and_impossible_truths(tmp_path):
    camp = write_campaign(tmp_path, name="real", text=DEMO_LIKE)
    r = run_clog("plan", str(camp), "--power", "--n-rep", "10", cwd=tmp_path, timeout=300)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "--phi50" in r.stderr
    assert "no synthetic: block" in r.stderr
    r = run_clog("plan", str(camp), "--power", "--n-rep", "10", "--phi50", "0.25", "--width",
                 "0.05", cwd=tmp_path, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "true φ̄95 0.397 lies beyond the physical φ̄ range 0–0.36" in r.stdout
    assert "UNBOUNDED" in r.stdout and "e+" not in r.stdout


def test_analysis_help_speaks_to_users(tmp_path):
    import click
    from clogcampaign.cli import main
    for cmd in ("analyze", "report", "plan"):
        command = main.commands[cmd]
        missing = [p.name for p in command.params if isinstance(p, click.Option) and not p.help]
        assert missing == [], (cmd, missing)
        r = run_clog(cmd, "--help", cwd=tmp_path, check=True)
        assert "issue" not in r.stdout.lower(), cmd
        assert "(4.1)" not in r.stdout or "log-odds" in r.stdout, cmd
