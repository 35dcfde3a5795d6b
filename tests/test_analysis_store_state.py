"""The analysis knows what state the store is in: stale fits, empty and partial stores.

Each test builds a synthetic store (partial, complete then extended, empty) and drives the
``clog`` CLI on it as a user would.
"""
from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from analysis.fit import fit_dataset
from analysis.report import write_report
from analysis.state import NoFinishedTrial, fingerprint, fits_current, require_done, trial_counts
from analysis_data import make_dataset
from campaign_helpers import run_clog, write_campaign
from clogcampaign.collect import build_dataset, write_dataset
from clogcampaign.spec import load_campaign
from clogcampaign.store import Store


def _one_line_error(r):
    lines = r.stderr.strip().splitlines()
    return r.returncode == 2 and len(lines) == 1 and lines[0].startswith("error:")


# -- the fingerprint ----------------------------------------------------------------------------

def test_fingerprint_survives_netcdf_and_sees_one_more_finished_trial(tmp_path):
    ds, _ = make_dataset(trials=4, pending_prob=0.3, seed=2)
    write_dataset(ds, tmp_path / "d.nc")
    back = xr.load_dataset(tmp_path / "d.nc")
    back.attrs["created"] = "another time"
    assert fingerprint(back) == fingerprint(ds)
    more = ds.copy(deep=True)
    st = more["status"].values
    j = np.argwhere(st == "pending")[0]
    st[tuple(j)] = "done"
    more["status"].values = st
    assert fingerprint(more) != fingerprint(ds)
    fits = fit_dataset(ds, n_boot=0)
    assert fits.attrs["dataset_hash"] == fingerprint(ds)
    assert fits_current(fits, ds) == (True, "")
    ok, why = fits_current(fits, more)
    assert not ok and "another version of the dataset" in why
    assert not fits_current(fits, ds, n_boot=50)[0]


def test_fits_record_trial_counts_and_completeness():
    ds, _ = make_dataset(trials=6, pending_prob=0.25, fail_prob=0.05, seed=4)
    c = trial_counts(ds)
    assert c["pending"] > 0 and c["done"] + c["failed"] + c["pending"] == c["total"] == 60
    fits = fit_dataset(ds, n_boot=0)
    a = fits.attrs
    assert (a["dataset_trials_total"], a["dataset_trials_done"], a["dataset_trials_failed"],
            a["dataset_trials_pending"]) == (60, c["done"], c["failed"], c["pending"])
    assert a["dataset_complete"] == "no"
    assert a["dataset_pending_note"] == f"{c['pending']} of 60 trials pending"
    full = fit_dataset(make_dataset(trials=3, seed=4)[0], n_boot=0)
    assert full.attrs["dataset_complete"] == "yes" and full.attrs["dataset_trials_pending"] == 0


# -- the report on partial and empty data --------------------------------------------------------

def test_report_of_a_partial_dataset_has_a_pending_banner(tmp_path):
    ds, _ = make_dataset(trials=5, pending_prob=0.4, seed=5)
    c = trial_counts(ds)
    html = write_report(ds, fit_dataset(ds, n_boot=20), tmp_path / "r", survival=False,
                        max_combos=1).read_text()
    assert f"{c['pending']} of {c['total']} trials pending" in html
    assert "INCOMPLETE CAMPAIGN" in html
    full, _ = make_dataset(trials=5, seed=5)
    html = write_report(full, fit_dataset(full, n_boot=20), tmp_path / "f", survival=False,
                        max_combos=1).read_text()
    assert "INCOMPLETE CAMPAIGN" not in html and "trials pending" not in html


def test_report_of_stale_fits_says_so(tmp_path):
    ds, _ = make_dataset(trials=5, pending_prob=0.4, seed=6)
    full, _ = make_dataset(trials=5, seed=6)
    html = write_report(full, fit_dataset(ds, n_boot=20), tmp_path / "r", survival=False,
                        max_combos=1).read_text()
    assert "FITS FROM ANOTHER DATASET" in html


def test_report_of_a_dataset_without_a_done_trial_writes_nothing(tmp_path):
    ds, _ = make_dataset(trials=3, pending_prob=1.0, seed=1)
    with pytest.raises(NoFinishedTrial, match="no successfully finished trial"):
        write_report(ds, fit_dataset(ds, n_boot=0), tmp_path / "r")
    assert not (tmp_path / "r").exists()
    failed, _ = make_dataset(trials=3, fail_prob=1.0, seed=1)
    with pytest.raises(NoFinishedTrial, match="30 failed"):
        require_done(failed)


# -- the CLI on real synthetic stores ------------------------------------------------------------

def _empty_store(tmp_path, with_dataset):
    camp = write_campaign(tmp_path, name="syn", trials=2)
    spec, text = load_campaign(camp)
    st = Store(tmp_path / "runs" / "syn")
    st.create(text, "new")
    if with_dataset:  # the dataset an all-pending collect used to write
        write_dataset(build_dataset(spec, text, st), st.root / "dataset.nc")
    return st.root


def test_empty_store_one_line_errors_and_nothing_written(tmp_path):
    store = _empty_store(tmp_path, with_dataset=True)
    before = sorted(p.name for p in store.iterdir())
    for cmd in (["analyze", str(store), "--n-boot", "10"], ["report", str(store)]):
        r = run_clog(*cmd, cwd=tmp_path)
        assert _one_line_error(r), (cmd, r.returncode, r.stderr[-2000:])
        assert "no successfully finished trial" in r.stderr and "32 pending" in r.stderr
        assert sorted(p.name for p in store.iterdir()) == before, cmd
    assert not (store / "report").exists() and not (store / "fits.nc").exists()


def test_collect_and_status_on_an_empty_store(tmp_path):
    store = _empty_store(tmp_path, with_dataset=False)
    r = run_clog("collect", str(store), cwd=tmp_path)
    assert _one_line_error(r) and "no trial has finished yet" in r.stderr, r.stderr[-2000:]
    assert not (store / "dataset.nc").exists()
    # status is how a run is watched: an empty store is a valid state, said in words
    r = run_clog("status", str(store), cwd=tmp_path)
    assert r.returncode == 0 and "0 done, 0 failed, 0 running, 32 pending of 32" in r.stdout
    assert "no trial has finished yet" in r.stdout and not r.stderr.strip()
    assert "  w_d (dimensionless):" in r.stdout and "  phi (dimensionless):" in r.stdout
    r = run_clog("status", str(tmp_path / "nowhere"), cwd=tmp_path)
    assert _one_line_error(r) and "not a campaign store" in r.stderr


def test_report_refits_when_the_store_grew_and_honours_n_boot(tmp_path):
    camp = write_campaign(tmp_path, name="syn", trials=2)
    store = tmp_path / "runs" / "syn"
    run_clog("run", str(camp), "--no-progress", "--max-trials", "12", cwd=tmp_path, check=True)
    r = run_clog("analyze", str(store), "--n-boot", "40", cwd=tmp_path, check=True)
    assert "20 of 32 trials pending" in r.stdout
    old = xr.load_dataset(store / "fits.nc")
    assert old.attrs["dataset_trials_done"] + old.attrs["dataset_trials_failed"] == 12
    run_clog("run", str(camp), "--no-progress", cwd=tmp_path, check=True)   # finish it
    ds = xr.load_dataset(store / "dataset.nc")
    r = run_clog("report", str(store), "--n-boot", "40", cwd=tmp_path, check=True, timeout=300)
    assert "not used" in r.stderr and "another version of the dataset" in r.stderr, r.stderr
    html = (store / "report" / "index.html").read_text()
    assert fingerprint(ds) in html and "INCOMPLETE CAMPAIGN" not in html
    assert "FITS FROM ANOTHER DATASET" not in html
    # fits of this dataset, another --n-boot: refitted with it, not the stored 40
    run_clog("analyze", str(store), "--n-boot", "40", cwd=tmp_path, check=True)
    r = run_clog("report", str(store), "--n-boot", "7", cwd=tmp_path, check=True, timeout=300)
    assert "7 were asked for" in r.stderr
    html = (store / "report" / "index.html").read_text()
    assert "<th>n_boot</th><td style='text-align:left'>7</td>" in html
    # fits of this dataset and no --n-boot: reused without a note
    r = run_clog("report", str(store), cwd=tmp_path, check=True, timeout=300)
    assert "not used" not in r.stderr
    html = (store / "report" / "index.html").read_text()
    assert "<th>n_boot</th><td style='text-align:left'>40</td>" in html


def test_truncated_and_tampered_records_are_reported_not_pending(tmp_path):
    import json
    camp = write_campaign(tmp_path, name="syn", trials=2)
    store = tmp_path / "runs" / "syn"
    run_clog("run", str(camp), "--no-progress", "--max-trials", "6", cwd=tmp_path, check=True)
    recs = sorted((store / "trials").glob("*.json"))
    recs[0].write_bytes(recs[0].read_bytes()[:40])                           # truncated
    body = json.loads(recs[1].read_text())
    assert '"status": "done"' in body["payload"]
    body["payload"] = body["payload"].replace('"status": "done"', '"status": "failed"')  # tampered
    recs[1].write_text(json.dumps(body))
    r = run_clog("status", str(store), cwd=tmp_path, check=True)
    assert "4 done, 0 failed, 0 running, 26 pending, 2 corrupt of 32" in r.stdout, r.stdout
    assert "2 corrupt trial record(s)" in r.stdout and recs[0].name in r.stdout
    assert recs[0].exists() and recs[1].exists()          # status changes nothing
    r = run_clog("collect", str(store), cwd=tmp_path, check=True)
    assert "warning: 2 truncated or altered trial record(s) moved aside" in r.stderr, r.stderr
    ds = xr.load_dataset(store / "dataset.nc")
    assert ds.attrs["corrupt_records"] == 2 and "pending a rerun" in ds.attrs["corrupt_records_note"]
    r = run_clog("status", str(store), cwd=tmp_path, check=True)
    assert "2 record(s) found corrupt earlier and moved aside" in r.stdout
    write_report(ds, fit_dataset(ds, n_boot=0), tmp_path / "rep", survival=False, max_combos=1)
    assert "DAMAGED RECORDS" in (tmp_path / "rep" / "index.html").read_text()


def test_analyze_warns_when_the_store_has_records_the_dataset_lacks(tmp_path):
    from clogcampaign.runner import run_campaign
    camp = write_campaign(tmp_path, name="syn", trials=2)
    store = tmp_path / "runs" / "syn"
    run_clog("run", str(camp), "--no-progress", "--max-trials", "6", cwd=tmp_path, check=True)
    r = run_clog("analyze", str(store), "--n-boot", "0", cwd=tmp_path, check=True)
    assert "older than the store" not in r.stderr
    spec, text = load_campaign(camp)
    run_campaign(spec, text, Store(store), progress=False, max_trials=4)   # no collect after it
    r = run_clog("analyze", str(store), "--n-boot", "0", cwd=tmp_path, check=True)
    assert "is older than the store: 4 finished trial record(s) are not in it" in r.stderr
    assert "clog collect" in r.stderr
    r = run_clog("report", str(store), cwd=tmp_path, check=True, timeout=300)
    assert "4 finished trial record(s) are not in it" in (store / "report" / "index.html").read_text()
