"""Helpers for the framework tests: small synthetic campaigns and running the CLI."""
from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

SYN = """\
name: {name}
seed: 11
trials: {trials}
model: synthetic-logistic
synthetic: {{phi50: 0.1, width: 0.03, cost_seconds: {cost}}}
grid:
  phi: [0.04, 0.08, 0.12, 0.16]
  w_d: [1.8, 2.4]
  St: [0.1, 0.2]
  mu: [0.2, 1.0]
zip: [[w_d, St]]
"""

#: A tiny real LBM-DEM campaign: screening tier, reduced scene, D̄ = 0.25 (a trial is ~220 steps)
TINY_LBM = """\
name: tiny-lbm
seed: 7
trials: {trials}
scene:
  h_d: 4
  l_d: 8
  ridge:
    count: 1
  stop_D: 0.25
  fidelity: screening
grid:
  w_d: 2.0
  phi: [0.2]
  St: 0.3
"""


def write_campaign(dirpath: Path, name="syn", trials=3, cost=0.0, text=None) -> Path:
    p = Path(dirpath) / f"{name}.yaml"
    p.write_text(text if text is not None else SYN.format(name=name, trials=trials, cost=cost))
    return p


def clog_cmd(*args) -> list[str]:
    return [sys.executable, "-c", "from clogcampaign.cli import main; main()", *args]


def run_clog(*args, cwd, check=False, timeout=120):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.run(clog_cmd(*args), cwd=cwd, capture_output=True, text=True, env=env,
                          timeout=timeout, check=check)


def dedent(s: str) -> str:
    return textwrap.dedent(s)
