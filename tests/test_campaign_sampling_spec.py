"""The ``sampling:`` block: adaptive φ̄ sampling is validated like the rest of a campaign (one
line naming the field and the allowed values, exit 2, nothing written); grid stays the default."""
from __future__ import annotations

import pytest
from click.testing import CliRunner

from clogcampaign.cli import main
from clogcampaign.expand import trials as expand_trials
from clogcampaign.spec import allowed_phis, is_adaptive, parse_campaign

BASE = """\
name: ad
seed: 1
model: synthetic-logistic
synthetic: {phi50: 0.1, width: 0.02}
"""
OK = "sampling: {mode: adaptive, budget: 40, batch: 10, phi: {start: 0.01, stop: 0.3}}\n"

BAD = [
    ("mode-unknown", BASE + OK.replace("adaptive", "smart"),
     "sampling.mode: must be 'grid' or 'adaptive'"),
    ("not-a-mapping", BASE + "sampling: adaptive\n", "sampling: must be a mapping with keys from: mode"),
    ("unknown-key", BASE + OK.replace("budget", "budgt"),
     "sampling.budgt: unknown key; allowed: mode, budget, batch, phi, target_width"),
    ("budget-missing", BASE + OK.replace("budget: 40, ", ""), "sampling.budget: required with mode: adaptive"),
    ("batch-missing", BASE + OK.replace("batch: 10, ", ""), "sampling.batch: required with mode: adaptive"),
    ("phi-missing", BASE + OK.replace(", phi: {start: 0.01, stop: 0.3}", ""),
     "sampling.phi: required with mode: adaptive"),
    ("budget-zero", BASE + OK.replace("budget: 40", "budget: 0"), "sampling.budget: must be greater than 0"),
    ("budget-text", BASE + OK.replace("budget: 40", "budget: many"), "sampling.budget: must be a valid integer"),
    ("batch-above-budget", BASE + OK.replace("batch: 10", "batch: 50"),
     "sampling.batch: batch 50 exceeds budget 40"),
    ("phi-stop-range", BASE + OK.replace("stop: 0.3", "stop: 0.5"),
     "sampling.phi.stop: value 0.5 out of range; allowed (0, 0.36]"),
    ("phi-start-zero", BASE + OK.replace("start: 0.01", "start: 0"),
     "sampling.phi.start: value 0 out of range; allowed (0, 0.36]"),
    ("phi-reversed", BASE + OK.replace("start: 0.01, stop: 0.3", "start: 0.3, stop: 0.01"),
     "sampling.phi: start 0.3 must be below stop 0.01"),
    ("phi-step-zero", BASE + OK.replace("stop: 0.3}", "stop: 0.3, step: 0}"),
     "sampling.phi.step: must be greater than 0"),
    ("phi-unknown-key", BASE + OK.replace("stop: 0.3}", "stop: 0.3, num: 3}"),
     "sampling.phi.num: unknown key; allowed: start, stop, step"),
    ("target-negative", BASE + OK.replace("batch: 10", "batch: 10, target_width: -0.1"),
     "sampling.target_width: must be greater than 0"),
    ("grid-phi-too", BASE + OK + "grid: {phi: 0.1}\n", "grid.phi: mode: adaptive chooses φ̄ from sampling.phi"),
    ("trials-too", BASE + "trials: 3\n" + OK, "trials: mode: adaptive sets the trials by sampling.budget"),
    ("grid-mode-budget", BASE + "trials: 3\nsampling: {mode: grid, budget: 40}\ngrid: {phi: 0.1}\n",
     "sampling.budget: is only allowed with mode: adaptive (allowed modes: grid, adaptive)"),
    ("grid-mode-no-trials", BASE + "grid: {phi: 0.1}\n", "trials: required key is missing"),
]


@pytest.mark.parametrize("name,text,needle", BAD, ids=[b[0] for b in BAD])
def test_bad_sampling_block_one_line_exit_2_nothing_written(tmp_path, monkeypatch, name, text, needle):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "c.yaml").write_text(text)
    result = CliRunner().invoke(main, ["run", "c.yaml", "--no-progress"])
    assert result.exit_code == 2, (result.output, result.exception)
    err = result.stderr.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith("error: ") and needle in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml"], "something was written"


def test_adaptive_block_parses_with_default_step():
    spec = parse_campaign(BASE + OK)
    assert is_adaptive(spec) and spec.sampling.phi.step == 0.01
    assert allowed_phis(spec)[:3] == [0.01, 0.02, 0.03] and allowed_phis(spec)[-1] == 0.3
    assert len(allowed_phis(spec)) == 30


def test_grid_is_the_default_and_an_explicit_grid_mode_changes_nothing():
    grid = BASE + "trials: 2\ngrid: {phi: [0.05, 0.1]}\n"
    plain, explicit = parse_campaign(grid), parse_campaign(grid + "sampling: {mode: grid}\n")
    assert plain.sampling.mode == "grid" and not is_adaptive(plain)
    assert [t.trial_id for t in expand_trials(plain)] == [t.trial_id for t in expand_trials(explicit)]
