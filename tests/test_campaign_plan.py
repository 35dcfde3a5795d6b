"""clog plan: derived parameters of a point against the values docs/design.md §3 states for the paper scene."""
from __future__ import annotations

import math
import signal
import subprocess
import time

import pytest

from campaign_helpers import clog_cmd, run_clog, write_campaign


def _as_from_a_terminal():
    """Child set-up for the Ctrl-C tests: SIGINT at its default and unblocked, as in a process a
    terminal starts. (A shell starts background jobs with SIGINT ignored, and a Python started
    so keeps ignoring it; the tests run the same wherever they are started from.)"""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
from clogcampaign.plan import plan_table
from clogcampaign.spec import parse_campaign

LBM = """\
name: p
seed: 1
trials: 2
grid:
  phi: [0.1]
  {extra}
"""


def _row(extra):
    _, rows = plan_table(parse_campaign(LBM.format(extra=extra)))
    return rows[0]


def test_paper_scene_units_match_design():
    r = _row("St: 0.1")
    # docs/design.md §3: St = 0.1 ↔ ⟨v⟩ ≈ 0.051 m/s, δx = 0.5 µm, δt ≈ 4.2e-8 s, ⟨v⟩ ≈ 0.0043 lu,
    # ≈ 4.7e5 steps for D̄ = 200 (tolerance: the 2 significant figures docs/design.md gives)
    assert r["v_mean_si"] == pytest.approx(9 * 0.1 * 1e-6 / (3.5 * 5e-6), rel=1e-12)
    assert r["v_mean_si"] == pytest.approx(0.051, abs=0.0005)
    assert r["dx_si"] == pytest.approx(0.5e-6, rel=1e-12)
    assert r["dt_si"] == pytest.approx(4.2e-8, rel=0.01)
    assert r["v_mean_lu"] == pytest.approx(0.0043, rel=0.01)
    assert r["lbm_steps_estimate"] == pytest.approx(4.7e5, rel=0.01)
    # ⟨v⟩ = G w²/(12 ρ ν) with w = 1.8 d
    assert r["G_si"] * (1.8 * 5e-6) ** 2 / (12 * 1000 * 1e-6) == pytest.approx(r["v_mean_si"], rel=1e-12)


def test_knob_and_group_give_the_same_point():
    by_G = _row("G: 8.0e6\n  w_d: 1.8")
    by_St = _row(f"St: {by_G['St']!r}\n  w_d: 1.8")
    assert by_St["G_si"] == pytest.approx(8.0e6, rel=1e-9)
    # Hamaker constant from table 1 → Ad_w → back to the Hamaker constant (root solve)
    by_A = _row("St: 0.1\n  A132: 18.7e-21")
    assert by_A["F_a_wall_si"] == pytest.approx(42.78e-9, rel=0.005)  # table 1
    by_Ad = _row(f"St: 0.1\n  Ad_w: {by_A['Ad_w']!r}")
    assert by_Ad["A132"] == pytest.approx(18.7e-21, rel=1e-6)


def test_n_sub_follows_paper_floor_and_says_why():
    r0 = _row("St: 0.1")
    assert r0["n_sub"] >= 1 and r0["n_sub_reason"]
    r9 = _row("St: 0.1\n  Ad_w: 4.5")
    assert r9["n_sub"] >= 8 and r9["n_sub_reason"].split(":")[0] in ("paper", "contact", "dlvo_wall", "dlvo_pair")


def test_plan_cli_prints_counts_and_writes_nothing(tmp_path):
    camp = write_campaign(tmp_path, trials=3)
    r = run_clog("plan", str(camp), cwd=tmp_path, check=True)
    assert "grid points: 16" in r.stdout and "trials: 48" in r.stdout and "SYNTHETIC" in r.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == [camp.name]


def test_ctrl_c_stops_cleanly_and_resume_finishes(tmp_path):
    camp = write_campaign(tmp_path, trials=3, cost=0.2)
    p = subprocess.Popen(clog_cmd("run", str(camp), "--workers", "2", "--no-progress"), cwd=tmp_path,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=_as_from_a_terminal)
    store = tmp_path / "runs" / "syn" / "trials"
    # interrupt mid-run: once two trials are recorded (worker start-up takes tens of seconds on
    # a loaded 2-core machine, so the wait is bounded generously, and a run that never got there
    # fails here, saying so, rather than as a wrong exit code)
    deadline = time.time() + 300
    while time.time() < deadline and not (store.exists() and len(list(store.glob("*.json"))) >= 2):
        time.sleep(0.05)
    assert len(list(store.glob("*.json"))) >= 2, "no two trials recorded within 300 s"
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=300)
    assert p.returncode == 130, (out, err)
    assert "interrupted" in err and "resume" in err
    assert not list((tmp_path / "runs" / "syn" / "claims").glob("*.claim"))
    r = run_clog("run", str(camp), "--no-progress", cwd=tmp_path, check=True)
    assert "48 done" in r.stdout


def test_plan_names_a_grid_point_per_n_sub_reason_and_units_in_headers(tmp_path):
    from clogcampaign.plan import n_sub_lines
    spec = parse_campaign(LBM.format(extra="St: 0.1\n  Ad_w: [0.0, 4.5, 70.0]"))
    _, rows = plan_table(spec)
    lines = n_sub_lines(spec, rows)
    assert len(lines) == len({r["n_sub_reason"] for r in rows}) >= 2
    for line in lines:
        assert "Ad_w=" in line and "phi=0.1" in line, line
    camp = tmp_path / "p.yaml"
    camp.write_text(LBM.format(extra="St: 0.1\n  Ad_w: [0.0, 4.5, 70.0]"))
    r = run_clog("plan", str(camp), cwd=tmp_path, check=True)
    assert "v_mean_si (m s-1)" in r.stdout and "G_si (Pa m-1)" in r.stdout and "dt_si (s)" in r.stdout
    assert all("Ad_w=" in ln for ln in r.stdout.split("n_sub chosen by:")[1].strip().splitlines())


def test_ctrl_c_to_the_process_group_during_worker_start_up_is_clean(tmp_path):
    """A terminal's Ctrl-C goes to the whole process group, workers included. Sent while the
    workers are still starting, it gives no worker traceback, exit 130, and the count the
    'interrupted' line gives is what the store holds (what clog status shows)."""
    import os
    import re
    camp = write_campaign(tmp_path, trials=3, cost=0.2)
    p = subprocess.Popen(clog_cmd("run", str(camp), "--workers", "2", "--no-progress"), cwd=tmp_path,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True, preexec_fn=_as_from_a_terminal)
    store = tmp_path / "runs" / "syn"
    deadline = time.time() + 300
    while time.time() < deadline and not (store / "claims").exists():
        time.sleep(0.01)
    time.sleep(0.3)                      # the pool is spawning its workers now
    os.killpg(p.pid, signal.SIGINT)
    out, err = p.communicate(timeout=300)
    assert p.returncode == 130, (out, err)
    assert "Traceback" not in err and "Fatal Python error" not in err, err
    m = re.search(r"interrupted: (\d+)/48 trials finished", err)
    assert m, err
    assert int(m.group(1)) == len(list((store / "trials").glob("*.json")))
    assert not list((store / "claims").glob("*.claim"))


def test_plan_projects_trial_cost_from_the_tiers_measured_step_rate():
    """est_trial_s = the tier's measured s/step × LBM steps × fluid nodes / those of the bench
    scene: on the paper's own scene the node ratio is 1, a reduced scene costs less by its node
    ratio, and custom numerics (no measured rate) say the cost is not available."""
    from clogcampaign.collect import fidelity_attrs
    base = "name: c\nseed: 1\ntrials: 3\nscene: {fidelity: %s%s}\ngrid: {w_d: 1.8, G: 8.0e6, phi: 0.1}\n"
    spec = parse_campaign(base % ("paper", ""))
    info, rows = plan_table(spec)
    sps = fidelity_attrs(spec)["fidelity_seconds_per_step"]
    assert rows[0]["est_trial_s"] == pytest.approx(sps * rows[0]["lbm_steps_estimate"], rel=1e-12)
    assert info["estimated cost"].startswith(f"{3 * rows[0]['est_trial_s']:.3g} s")
    small = parse_campaign(base % ("paper", ", h_d: 5"))
    _, rows_s = plan_table(small)
    from clogcampaign.models.lbm_dem import build_scene
    ratio = (build_scene(small, {"w_d": 1.8, "G": 8.0e6, "phi": 0.1}).derived["fluid_nodes"]
             / build_scene(spec, {"w_d": 1.8, "G": 8.0e6, "phi": 0.1}).derived["fluid_nodes"])
    assert 0 < ratio < 1
    assert rows_s[0]["est_trial_s"] == pytest.approx(sps * rows_s[0]["lbm_steps_estimate"] * ratio, rel=1e-12)
    custom = parse_campaign(base % ("custom", ", resolution: 7"))
    info_c, rows_c = plan_table(custom)
    assert "est_trial_s" not in rows_c[0] and info_c["estimated cost"].startswith("not available")
