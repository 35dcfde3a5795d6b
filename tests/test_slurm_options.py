"""The `--slurm` JSON is checked before anything is submitted or written: an unknown key or a
wrong type is one line naming the key, exit 2; the README's example is valid. (No scheduler
needed: these run in `make test`.)"""
from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from campaign_helpers import run_clog, write_campaign
from clogcampaign.errors import CampaignError
from clogcampaign.slurm import SlurmOptions, parse_slurm_json, scheduler_address

README = Path(__file__).resolve().parent.parent / "README.md"


@pytest.mark.parametrize("text, key, words", [
    ('{"jobs": 2, "queues": "debug"}', "--slurm.queues", "unknown key; allowed: jobs, queue"),
    ('{"cores": "4"}', "--slurm.cores", "valid integer"),
    ('{"cores": 4.0}', "--slurm.cores", "valid integer"),
    ('{"jobs": 0}', "--slurm.jobs", "greater than or equal to 1"),
    ('{"walltime": "four hours"}', "--slurm.walltime", "pattern"),
    ('{"job_extra_directives": "--qos=long"}', "--slurm.job_extra_directives", "valid list"),
    ('[1, 2]', "--slurm", "must be a JSON object"),
    ('{"cores": 4', "--slurm", "not valid JSON"),
])
def test_bad_slurm_json_names_the_key(text, key, words):
    with pytest.raises(CampaignError) as e:
        parse_slurm_json(text)
    assert e.value.path == key and words in e.value.one_line(), e.value.one_line()


def test_clog_run_refuses_bad_slurm_json_in_one_line_and_writes_nothing(tmp_path):
    camp = write_campaign(tmp_path, trials=1)
    r = run_clog("run", str(camp), "--store", str(tmp_path / "s"), "--executor", "dask",
                 "--slurm", '{"jobs": 2, "memroy": "4GB"}', cwd=tmp_path)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "--slurm.memroy: unknown key" in r.stderr
    assert not (tmp_path / "s").exists()


def test_readme_example_is_valid_and_matches_the_slurm_tests():
    m = re.search(r"--slurm '(\{.*?\})'", README.read_text(encoding="utf-8"))
    assert m, "no --slurm example in the README"
    opts = parse_slurm_json(m.group(1))
    assert opts.jobs == 2 and opts.queue == "debug" and opts.walltime == "00:15:00"
    from test_slurm import _jobs_json
    used = json.loads(_jobs_json(Path("/x")))
    readme = json.loads(m.group(1))
    assert {k: v for k, v in used.items() if k not in ("log_directory", "local_directory")} == \
        {k: v for k, v in readme.items() if k != "log_directory"}


def test_scheduler_listens_at_one_address_without_dashboard():
    assert scheduler_address(SlurmOptions(scheduler_host="10.0.0.5")) == {
        "host": "10.0.0.5", "dashboard_address": None}
    assert scheduler_address(SlurmOptions(interface="ib0")) == {
        "interface": "ib0", "dashboard_address": None}
    assert scheduler_address(SlurmOptions())["host"]      # this host's name, never all interfaces
