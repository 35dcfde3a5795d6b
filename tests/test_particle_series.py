"""The particle series (clogcampaign.particle_series, `clog trial --particles`) and the deposit
figures drawn from it (analysis.snapshots): the file holds what the snapshots held, taking
snapshots does not change the trajectory, the moments picked are the exit rate's dips, and bad
options are one line, exit 2, nothing written."""
from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr

from analysis.snapshots import (SnapshotSpec, dip_moments, exit_rate_ratio, final_decline_onset,
                                load_series, snapshot_command, snapshot_figure, snapshot_section, transit_time)
from campaign_helpers import TINY_LBM, run_clog, write_campaign
from clogcampaign.particle_series import FORMAT, AtD, ParticleSeries, Tee

CELL = {"d": 5e-6, "x_hi": 1e-5, "h": 2e-5, "l": 4e-5,
        "ridge_boxes": np.array([[0, 1e-6, 0, 2e-5, 1.5e-5, 2e-5]]), "v_stationary": 1e-3}


def _snap(step, n, D=None, exits=0):
    rng = np.random.default_rng(step)
    return {"step": step, "t": step * 1e-7, "D": step / 100 if D is None else D, "exits": exits,
            "particles": {"position": rng.random((n, 3)) * 1e-5, "radius": np.full(n, 2.5e-6),
                          "velocity": rng.random((n, 3)) * 1e-2},
            "cell_si": CELL}


def test_series_pads_each_snapshot_to_the_most_particles_and_reads_back(tmp_path):
    w = ParticleSeries(tmp_path / "s.nc")
    snaps = [_snap(0, 0), _snap(100, 3, exits=1), _snap(200, 5, exits=4)]
    for s in snaps:
        w(s)
    path = w.close({"campaign": "c", "trial": 2})
    ds = load_series(path)
    assert ds.attrs["format"] == FORMAT and ds.attrs["campaign"] == "c" and ds.attrs["trial"] == 2
    assert ds.sizes["snapshot"] == 3 and ds.sizes["particle"] == 5
    np.testing.assert_array_equal(ds["exits"].values, [0, 1, 4])
    np.testing.assert_array_equal(ds["step"].values, [0, 100, 200])
    for i, s in enumerate(snaps):
        n = len(s["particles"]["radius"])
        got = ds["position"].values[i]
        np.testing.assert_allclose(got[:n], s["particles"]["position"], rtol=1e-6)   # float32
        assert np.isnan(got[n:]).all() and np.isnan(ds["radius"].values[i, n:]).all()
    np.testing.assert_allclose(ds["ridge_box"].values, CELL["ridge_boxes"])
    assert ds.attrs["l"] == CELL["l"] and ds.attrs["v_stationary"] == CELL["v_stationary"]


def test_an_empty_series_or_another_file_is_refused(tmp_path):
    with pytest.raises(ValueError, match="no snapshot"):
        ParticleSeries(tmp_path / "e.nc").close()
    assert not (tmp_path / "e.nc").exists()
    xr.Dataset({"a": ("x", [1.0])}).to_netcdf(tmp_path / "other.nc")
    with pytest.raises(ValueError, match="not a particle series"):
        load_series(tmp_path / "other.nc")


def test_at_d_forwards_the_first_snapshot_at_or_after_each_value():
    got = []
    f = Tee(AtD(got.append, [0.5, 0.2, 3.0]), None)
    for D in (0.0, 0.1, 0.25, 0.3, 0.6, 0.7, 2.0):
        f({"D": D})
    assert [s["D"] for s in got] == [0.25, 0.6]      # 0.2 at 0.25, 0.5 at 0.6, 3.0 never reached


def _pausing_trial():
    """Exits at a steady rate over D̄ 0–100 (one D̄ per ms), with the flow arrested (no exit, D̄
    standing) for 8 ms at D̄ 60: the dip."""
    t = np.arange(0.0, 108.0, 0.5) * 1e-3
    D = np.where(t < 60e-3, t * 1e3, np.where(t < 68e-3, 60.0, t * 1e3 - 8.0))
    exits = np.floor(6.0 * D)
    return t, D, exits


def test_the_dip_is_where_the_exit_rate_fell_and_the_end_is_always_shown():
    t, D, e = _pausing_trial()
    assert transit_time(t, D) == pytest.approx(1e-3)
    r = exit_rate_ratio(t, D, e)
    assert np.isnan(r[D < 20]).all()
    assert np.nanmedian(r) == pytest.approx(1.0, abs=0.05)
    m = dip_moments(t, D, e)
    assert [x.kind for x in m] == ["dip", "end"]
    assert 62e-3 <= m[0].t <= 66e-3 and m[0].D == 60.0 and m[0].ratio < 0.1
    assert m[-1].index == len(t) - 1
    # a steady trial has no dip below the threshold: its lowest rate is shown instead
    steady = dip_moments(t, t * 1e3, np.floor(6e3 * t))
    assert [x.kind for x in steady] == ["dip", "end"] and steady[0].ratio > 0.5


def test_a_gradual_arrest_shows_where_its_final_decline_began():
    """Exits at 6 per D̄ until t 60 ms, the rate then falling linearly to 0 at 80 ms, and arrest
    (no exit, D̄ standing) to 86 ms: the deepest point is the end itself, so no dip is shown, but
    the onset is the first snapshot from which the rate stays below half the median, ~70 ms
    (the 5 ms window smears it by up to 2.5 ms)."""
    t = np.arange(0.0, 86.0, 0.5) * 1e-3
    speed = np.clip((80e-3 - t) / 20e-3, 0.0, 1.0)            # D̄ per ms, relative
    D = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * 0.5)])
    e = np.floor(6.0 * D)
    r = exit_rate_ratio(t, D, e)
    m = dip_moments(t, D, e)
    assert [x.kind for x in m] == ["onset", "end"]
    on = m[0]
    assert on.index == final_decline_onset(r)
    assert 67e-3 <= on.t <= 73e-3 and on.ratio < 0.5 and r[on.index - 1] >= 0.5
    assert (r[on.index:] < 0.5).all()
    # a trial that recovers has no onset: the pause of _pausing_trial is a dip, not a decline
    assert final_decline_onset(exit_rate_ratio(*_pausing_trial())) is None


def test_taking_snapshots_leaves_the_trajectory_bit_identical(one_numba_thread):
    from solver import Scene, run_trial
    sc = Scene(w_d=2.0, phi=0.2, St=0.3, resolution=6, h_d=4.0, l_d=8.0, ridge_count=1, stop_D=0.5)
    series = ParticleSeries("unused.nc")
    plain = run_trial(sc, 7).as_record()
    snapped = run_trial(sc, 7, snapshot=(40, series)).as_record()
    for rec in (plain, snapped):
        rec.pop("wall_time")
    assert json.dumps(plain, sort_keys=True) == json.dumps(snapped, sort_keys=True)
    ds = series.dataset()
    assert (np.diff(ds["D"].values) >= 0).all() and (np.diff(ds["exits"].values) >= 0).all()
    assert int(ds["exits"].values[-1]) <= plain["series"]["exits"][-1]


def test_clog_trial_particles_file_the_figure_and_the_page_section(tmp_path, monkeypatch):
    """A real trial (screening, reduced scene, D̄ 0.25): --particles and --vtk at chosen D̄ in one
    run; the figure and the page's section are drawn from the file and name the replay's outcome
    against the store's record (here none: the store is absent)."""
    monkeypatch.setenv("NUMBA_NUM_THREADS", "1")
    camp = write_campaign(tmp_path, text=TINY_LBM.format(trials=1))
    r = run_clog("trial", str(camp), "--point", "phi=0.2", "--every", "20", "--particles", "p.nc",
                 "--vtk", "vtk", "--vtk-at-D", "0.1", cwd=tmp_path, timeout=1800)
    assert r.returncode == 0, r.stderr[-2000:]
    ds = load_series(tmp_path / "p.nc")
    assert ds.sizes["snapshot"] >= 5 and ds.attrs["campaign"] == "tiny-lbm"
    assert "clog trial" in ds.attrs["command"] and ds.attrs["status"] == "done"
    live = np.isfinite(ds["radius"].values)
    np.testing.assert_allclose(ds["radius"].values[live], 2.5e-6, rtol=1e-6)
    z = ds["position"].values[..., 2][live]
    assert (z >= 0).all() and (z <= ds.attrs["l"]).all()
    # --vtk-at-D 0.1: one fluid snapshot, the first at or after D̄ 0.1
    assert len(list((tmp_path / "vtk").glob("fluid_*.vti"))) == 1
    entry = SnapshotSpec(title="tiny", campaign=str(camp), store="absent", file="p.nc",
                         point=["phi=0.2"], every=20)
    assert snapshot_command(entry) == f"clog trial {camp} --point phi=0.2 --trial 0 --every 20 --particles p.nc"
    lines = snapshot_section([entry], tmp_path, tmp_path / "figs", lambda store: None)
    text = "\n".join(lines)
    assert "The replay did not clog; `absent` has no record" in text
    assert (tmp_path / "figs" / "snapshots-p.png").stat().st_size > 10_000
    assert "| end |" in text


@pytest.mark.parametrize("args, field", [
    (["--vtk-at-D", "60"], "--vtk-at-D"),                       # needs --vtk
    (["--vtk", "v", "--vtk-at-D", "sixty"], "--vtk-at-D"),
    (["--vtk", "v", "--vtk-at-D", "-1"], "--vtk-at-D"),
])
def test_bad_snapshot_options_are_one_line_exit_2_nothing_written(tmp_path, args, field):
    camp = write_campaign(tmp_path, text=TINY_LBM.format(trials=1))
    before = set(tmp_path.iterdir())
    r = run_clog("trial", str(camp), "--point", "phi=0.2", "--particles", "p.nc", *args, cwd=tmp_path)
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and field in r.stderr
    assert set(tmp_path.iterdir()) == before


def test_the_make_target_lists_the_replays_whose_file_is_missing(tmp_path, capsys):
    from analysis.snapshots import main
    study = tmp_path / "study.yaml"
    study.write_text("title: t\nsections: []\nsnapshots:\n"
                     "  - {title: a, campaign: c.yaml, store: s, file: a.nc, point: [w_d=1.8], trial: 2}\n"
                     "  - {title: b, campaign: c.yaml, store: s, file: b.nc}\n")
    (tmp_path / "b.nc").write_text("")
    assert main([str(study), "--root", str(tmp_path)]) == 0
    assert capsys.readouterr().out.splitlines() == [
        "clog trial c.yaml --point w_d=1.8 --trial 2 --every 1000 --particles a.nc"]
    assert main([str(study), "--root", str(tmp_path), "--all"]) == 0
    assert len(capsys.readouterr().out.splitlines()) == 2
    study.write_text("title: t\nsections: []\nsnapshots:\n  - {title: a, campaign: c.yaml}\n")
    assert main([str(study)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "snapshots.0.store" in err[0]
