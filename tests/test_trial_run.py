"""run_trial (solver.trial.run) on small, coarse test cells (d/δx = 6, reduced h, l, D̄;
so these are checks of the machinery and of outcomes that must hold at any resolution, not of
the paper's numbers). Single-threaded: the machine is shared."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from solver import Scene, TrialResult, run_trial
from solver.trial.run import Trial
from solver.dem import make_state
from solver.errors import ParameterError

# a wide-enough cell that particles flow: w/d = 2, one ridge pair mid-channel
FLOW = dict(w_d=2.0, phi=0.2, St=0.3, resolution=6, h_d=4.0, l_d=8.0, ridge_count=1, stop_D=1.0)


pytestmark = pytest.mark.usefixtures("one_numba_thread")


def _strip(rec):
    """The record without its wall time, as canonical JSON (NaN == NaN there)."""
    rec = dict(rec)
    rec.pop("wall_time")
    return json.dumps(rec, sort_keys=True, allow_nan=True)


def test_unphysical_input_raises_before_any_step():
    with pytest.raises(ParameterError) as e:
        Scene(tau=0.5)
    assert e.value.field == "tau"
    with pytest.raises(ParameterError) as e:
        Scene(St=50.0, resolution=6)          # Poiseuille peak far above lattice Mach 0.1
    assert e.value.field == "St"
    with pytest.raises(ParameterError):
        Scene(phi=0.5)
    with pytest.raises(ParameterError):
        Scene(w_d=0.8)                        # w + a < d: no particle fits the channel


def test_aperture_below_d_clogs_at_once():
    """w − a < d (w/d = 1.05, a/d = 1/6 at d/δx = 6: aperture 5/6 d): every seed clogs (P = 1),
    before D̄ = 3 (the particles can travel at most ≈ 2 d to the ridge), with no exit.
    Clog window shortened to 5 d/⟨v⟩ for speed (the criterion is the same)."""
    sc = Scene(w_d=1.05, phi=0.3, St=0.3, resolution=6, h_d=4.0, l_d=8.0, ridge_count=1,
               stop_D=20.0, clog_window_d=5.0)
    for seed in (1, 2, 3):
        r = run_trial(sc, seed)
        assert r.status == "done", r.failure_reason
        assert r.clogged and r.outcome == "clogged"
        assert r.n_exits == 0 and r.n_injected >= 1
        assert 0.0 <= r.D_clog < 3.0 and r.t_clog < r.t_end
        rec = r.as_record()
        assert rec["clogged"] is True and math.isfinite(rec["D_clog"])
        json.dumps(rec, allow_nan=True)       # the store writes JSON


def test_same_scene_and_seed_is_bit_identical_and_seeds_differ():
    sc = Scene(**FLOW)
    snaps = {}

    def grab(key):
        def f(s):
            snaps[key] = s["particles"]["position"].copy()
        return f

    a = run_trial(sc, 7, snapshot=(50, grab("a")))
    b = run_trial(sc, 7, snapshot=(50, grab("b")))
    c = run_trial(sc, 8, snapshot=(50, grab("c")))
    assert a.status == b.status == c.status == "done"
    assert a.n_injected > 3
    assert _strip(a.as_record()) == _strip(b.as_record())
    assert np.array_equal(snaps["a"], snaps["b"])
    # a different trial seed gives a different injection (positions differ, not just shifted)
    assert snaps["a"].shape != snaps["c"].shape or not np.array_equal(snaps["a"], snaps["c"])
    assert a.as_record()["series"]["D"] != c.as_record()["series"]["D"]
    # the record has what the framework stores
    rec = a.as_record()
    for k in ("status", "clogged", "failure_reason", "t_clog", "D_clog", "D_end", "t_end",
              "phi_achieved", "n_sub", "series", "wall_time", "n_sub_reason", "steps"):
        assert k in rec
    assert set(rec["series"]) >= {"D", "t", "exits", "v"}
    assert len(rec["series"]["D"]) <= 200
    assert rec["D_end"] >= FLOW["stop_D"] and not rec["clogged"]
    assert 0.05 < rec["phi_achieved"] < 0.3          # centre-count φ̄ of the region, target 0.2


class _Kill(Exception):
    pass


class _MemCheckpoint:
    """Saves every 120 steps (deterministic); 'kills' the run after the second save."""

    every_seconds = 1e9
    every_steps = 120

    def __init__(self, blob=None, kill_after=None):
        self.blob = blob
        self.saves = 0
        self.kill_after = kill_after

    def load(self):
        return self.blob

    def save(self, data):
        self.blob = data
        self.saves += 1
        if self.kill_after is not None and self.saves >= self.kill_after:
            raise _Kill()


_FRESH = r"""
import json, os, sys, numba
import clogcampaign
numba.set_num_threads(1)
from solver import Scene, run_trial
mode, path, scene = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
class Kill(Exception):
    pass
class C:
    every_seconds = 1e9
    every_steps = 120
    saves = 0
    def load(self):
        return open(path, "rb").read() if mode == "restore" else None
    def save(self, data):
        if mode == "kill":
            self.saves += 1
            if self.saves >= 2:
                open(path, "wb").write(data)
                os._exit(0)       # killed: nothing after the second checkpoint runs
r = run_trial(Scene(**scene), 11, checkpoint=C() if mode != "plain" else None)
rec = r.as_record(); rec.pop("wall_time")
print("RESULT" + json.dumps(rec, sort_keys=True, allow_nan=True))
"""


def test_checkpoint_restart_is_bit_identical(tmp_path):
    sc = Scene(**FLOW)
    ref = run_trial(sc, 11)
    assert ref.steps > 240
    ck = _MemCheckpoint(kill_after=2)
    with pytest.raises(_Kill):
        run_trial(sc, 11, checkpoint=ck)
    # restore in this process
    again = run_trial(sc, 11, checkpoint=_MemCheckpoint(blob=ck.blob))
    assert _strip(again.as_record()) == _strip(ref.as_record())


def test_checkpoint_restart_in_fresh_processes_is_bit_identical(tmp_path):
    """Killed in one process, restored in another, against an uninterrupted third.

    All three load the same cached machine code. (Measured: a function JIT-compiled in a process
    and the same function loaded from Numba's cache can differ in the last bit of a result, so a
    run is compared only with runs of the same compiled code.)
    """
    path = tmp_path / "ck.bin"

    def fresh(mode):
        out = subprocess.run([sys.executable, "-c", _FRESH, mode, str(path), json.dumps(FLOW)],
                             capture_output=True, text=True, timeout=600, cwd=os.getcwd(),
                             env={**os.environ, "NUMBA_NUM_THREADS": "1"})
        assert out.returncode == 0, out.stderr[-2000:]
        lines = [x for x in out.stdout.splitlines() if x.startswith("RESULT")]
        return lines[0][6:] if lines else None

    warm = fresh("plain")            # puts every function the trial uses into the cache
    assert fresh("kill") is None and path.stat().st_size > 0
    assert warm is not None and fresh("restore") == fresh("plain")


def test_a_checkpoint_of_another_seed_is_refused():
    sc = Scene(**FLOW)
    ck = _MemCheckpoint(kill_after=1)
    with pytest.raises(_Kill):
        run_trial(sc, 3, checkpoint=ck)
    with pytest.raises(ParameterError):
        run_trial(sc, 4, checkpoint=_MemCheckpoint(blob=ck.blob))


def test_checkpoint_progress_says_where_the_trial_had_got_to():
    """What ``clog status --progress`` prints is the trial's own state at its checkpoint: the same
    step, t, D̄ and exits as a snapshot taken at that step; bytes that are not a checkpoint are
    refused."""
    from solver.trial.checkpoint import CheckpointError
    from solver.trial.run import checkpoint_progress
    snaps = []
    ck = _MemCheckpoint(kill_after=2)                   # saves at steps 120 and 240
    with pytest.raises(_Kill):
        run_trial(Scene(**FLOW), 11, checkpoint=ck, snapshot=(240, snaps.append))
    g = checkpoint_progress(ck.blob)
    at = snaps[-1]                                      # taken at step 240, before the save
    assert (g["step"], g["t"], g["D"], g["exits"]) == (240, at["t"], at["D"], at["exits"]) == \
        (at["step"], at["t"], at["D"], at["exits"])
    assert g["seed"] == 11 and g["D"] > 0 and g["injected"] >= g["present"] >= g["moving"] > 0
    assert g["state"] in ("flowing", "stalled") and g["wall_s"] > 0
    with pytest.raises(CheckpointError):
        checkpoint_progress(ck.blob[: len(ck.blob) // 2])


def test_forced_blow_up_is_a_failed_trial_with_a_diagnosis():
    sc = Scene(**FLOW)
    t = Trial(sc, 1)
    t.system.fluid.body_force = t.system.fluid.body_force * 30.0   # bypasses validation
    r = t.run()
    assert r.status == "failed" and r.outcome == "failed"
    assert r.steps > 0                     # the flow accelerated past the limit while stepping
    assert "Mach" in r.failure_reason, r.failure_reason
    rec = r.as_record()
    assert rec["status"] == "failed" and rec["clogged"] is False and rec["failure_reason"]

    t = Trial(sc, 1)
    t.system.fluid.f[3][5, 5, 5] = np.nan
    r = t.run()
    assert r.status == "failed" and "non-finite" in r.failure_reason, r.failure_reason

    # a particle's state turning NaN mid-run is caught by the per-step check
    t2 = Trial(sc, 1)
    t2.system.add_particles(make_state(
        [[t2.x_hi / 2, t2.d, 0.6 * t2.d * 8]], t2.R, sc.material().density,
        velocity=[[0.0, 0.0, np.nan]]))
    r = t2.run()
    assert r.status == "failed" and r.steps == 1 and "non-finite" in r.failure_reason, r.failure_reason


def test_progress_callback_and_snapshots():
    got, snaps = [], []
    sc = Scene(**{**FLOW, "stop_D": 0.3})
    r = run_trial(sc, 2, progress=got.append, snapshot=(40, snaps.append))
    assert r.status == "done" and len(got) >= 2
    assert {"D", "t", "exits", "n_particles"} <= set(got[-1])
    assert all(b["D"] >= a["D"] for a, b in zip(got, got[1:]))
    assert len(snaps) == r.steps // 40
    s = snaps[-1]
    n = len(s["particles"]["radius"])
    shape = (sc.derived["nx"], sc.derived["ny"], sc.derived["nz"])
    assert n > 0 and s["particles"]["position"].shape == (n, 3) == s["particles"]["velocity"].shape
    assert np.allclose(s["particles"]["radius"], sc.d / 2)
    assert s["fluid"]["u"].shape == (3,) + shape
    assert s["fluid"]["solid_fraction"].shape == shape == s["fluid"]["solid"].shape
    # the particles' solid volume on the lattice ≈ their volume (linear ε: within 10 %)
    vol = s["fluid"]["solid_fraction"].sum() * s["dx_si"] ** 3
    assert abs(vol / (n * np.pi * sc.d ** 3 / 6) - 1) < 0.1
    # mean streamwise fluid velocity of the same order as the nominal ⟨v⟩ (2.10)
    uz = s["fluid"]["u"][2][s["fluid"]["solid"] == 0].mean()
    assert 0.3 < uz / sc.derived["v_mean_si"] < 1.5


def test_scene_from_campaign_matches_the_scene_derivation():
    from clogcampaign.spec import SceneSpec
    from solver.trial.derive import derive
    spec = SceneSpec(resolution=6, h_d=6, l_d=12, stop_D=14, fidelity="screening",
                     ridge={"count": 3})
    params = {"w_d": 3.0, "phi": 0.15, "St": 0.3, "Ad_w": 0.0, "Ad_p": 0.0, "mu": 1.0}
    sc = Scene.from_campaign(params, spec)
    ref = derive(params, spec)
    for k, v in ref.items():
        assert sc.derived[k] == v, k
    assert (sc.resolution, sc.h_d, sc.l_d, sc.ridge_count, sc.stop_D) == (6, 6.0, 12.0, 3, 14.0)
    assert sc.derived["nx"] == 18 + 1 + 2 and sc.derived["nz"] == 72
    with pytest.raises(ParameterError):
        Scene.from_campaign({**params, "St": 40.0}, spec)


@pytest.mark.slow
def test_wide_channel_dilute_does_not_clog_over_D50():
    """w/d = 6 at φ̄ = 0.02 does not clog over D̄ = 50 (coarse: d/δx = 6, h/d = 8, l/d = 12,
    St = 0.1, 3 ridges at the paper's 4 d pitch)."""
    sc = Scene(w_d=6.0, phi=0.02, resolution=6, h_d=8.0, l_d=12.0, ridge_count=3, stop_D=50.0)
    r = run_trial(sc, 5)
    assert r.status == "done", r.failure_reason
    assert not r.clogged and r.D_end >= 50.0
    assert r.n_exits > 0


def test_inject_velocity_rest_starts_new_particles_at_rest_on_the_same_positions():
    """inject_velocity "rest" (an injection-rule ablation): the first injection puts the same
    particles at the same places (the same seed) but at rest; "fluid" gives them the local
    fluid velocity (streamwise, of the order of the nominal ⟨v⟩)."""
    out = {}
    for mode in ("fluid", "rest"):
        tr = Trial(Scene(**{**FLOW, "inject_velocity": mode}), 3)
        tr._inject()
        s, live = tr._live()
        out[mode] = (s.position[live].copy(), s.velocity[live].copy(), tr.scene.derived["v_mean_si"])
    (pf, vf, vm), (pr, vr, _) = out["fluid"], out["rest"]
    assert len(pf) > 0 and np.array_equal(pf, pr)
    assert not vr.any()
    assert 0.1 < np.median(vf[:, 2]) / vm < 2.0
    with pytest.raises(ParameterError, match="inject_velocity"):
        Scene(**{**FLOW, "inject_velocity": "still"})


def test_health_series_records_each_check_and_the_failing_one():
    """The health series (solver.trial.run.HEALTH_COLUMNS) holds the full check's measured values
    at each progress sample: within the checks' bars in a healthy trial, the last row equal to the
    same functions applied to the final state when it was taken there, the record's scalars the
    columns' maxima. In a forced blow-up its last row is the failing check (Mach above 0.3 at the
    failure's time), after rows below the bar."""
    from solver.trial import health
    from solver.trial.run import HEALTH_COLUMNS
    tr = Trial(Scene(**FLOW), 7)
    r = tr.run()
    assert r.status == "done"
    h, rec = r.health, r.as_record()
    assert tuple(h) == HEALTH_COLUMNS and len({len(v) for v in h.values()}) == 1
    assert len(h["t"]) >= 2 and np.all(np.diff(h["t"]) > 0) and h["t"][-1] <= r.t_end
    assert max(h["rho_dev_max"]) <= health.DENSITY_DEV_MAX and max(h["mach_max"]) <= health.MACH_MAX
    assert max(h["overlap_max_d"]) <= health.OVERLAP_MAX_D and max(h["mass_drift"]) <= 1e-6
    assert 0 < max(h["particle_v_max"]) < 1.0                 # m/s: particles move, slowly
    for k in ("rho_dev_max", "mach_max", "overlap_max_d", "particle_v_max"):
        assert rec[k] == max(h[k]) and rec["health"][k] == h[k]
    # the free-fluid column leaves out the nodes particles cover fully: never above the other
    assert all(f <= a for f, a in zip(h["rho_dev_free_max"], h["rho_dev_max"]))
    if h["t"][-1] == tr.system.t_si:
        rho, u = tr.system.fluid.fields()
        solid = tr.system.fluid.solid
        assert h["rho_dev_max"][-1] == health.density_deviation_max(rho, solid)
        assert h["mach_max"][-1] == health.lattice_mach(u)
        interior = tr.system.psm_weight() >= 1.0 - 1e-12
        assert interior.any()
        assert h["rho_dev_free_max"][-1] == health.density_deviation_max(rho, solid | interior)
        # the moving particles' interior excess: recomputed from the map's own entries
        m, live = tr.system._map, tr.system._map_live
        owner = np.repeat(np.arange(m.n_particles), np.diff(m.offsets))
        s = tr.system.dem.state
        want = []
        for p in range(m.n_particles):
            full = (owner == p) & (m.eps >= 1.0 - 1e-12)
            v = np.linalg.norm(s.velocity[live[p]])
            if live[p] >= 0 and full.any() and v >= tr.scene.v_stop_frac * tr.v_ref:
                want.append(abs(rho.reshape(-1)[m.node[full]].mean() - 1.0))
        assert want, "no moving particle covers a node fully"
        assert math.isclose(h["rho_int_moving_max"][-1], max(want), rel_tol=1e-12)
        assert h["rho_int_moving_max"][-1] <= h["rho_dev_max"][-1]
        assert rec["rho_int_moving_max"] == np.nanmax(h["rho_int_moving_max"])
    # a checkpoint written before the last column existed resumes with NaN in it
    st = tr.state_dict()
    st["health"] = st["health"][:, :-1]
    tr2 = Trial(Scene(**FLOW), 7)
    tr2.load_state_dict(st)
    assert len(tr2.health[0]) == len(HEALTH_COLUMNS) and math.isnan(tr2.health[0][-1])
    assert tr2.health[0][:-1] == tr.health[0][:-1]

    t = Trial(Scene(**FLOW), 1)
    t.system.fluid.body_force = t.system.fluid.body_force * 30.0   # bypasses validation
    r = t.run()
    assert r.status == "failed" and "fluid lattice Mach" in r.failure_reason, r.failure_reason
    h = r.health
    assert h["t"][-1] == t.system.t_si and h["mach_max"][-1] > health.MACH_MAX
    assert len(h["t"]) >= 2 and max(h["mach_max"][:-1]) <= health.MACH_MAX
    assert r.as_record()["mach_max"] == h["mach_max"][-1]


def _scale_node(fl, node, factor):
    """Scale one node's populations (density × factor, same velocity), in either storage."""
    from solver.lbm.lattice import W
    for i, f in enumerate(fl.f):
        f[node] = factor * (f[node] + fl.weight_shift * W[i]) - fl.weight_shift * W[i]


def test_density_check_reads_the_nodes_a_particle_does_not_cover_fully():
    """After a trial, real populations of single nodes scaled (density × s, same velocity; design
    §8 item 13): ×1.9 at a node inside a particle (B = 1 in the last step's map) passes the full
    check; ×1.9 at a partly covered node fails it, names that node and says it is partly covered;
    ×−0.1 at the interior node fails it as a non-positive density inside a particle."""
    from solver.trial import health
    from solver.trial.run import _Failed
    tr = Trial(Scene(**FLOW), 7)
    assert tr.run().status == "done"
    fl = tr.system.fluid
    B = tr.system.psm_weight()
    inside = np.argwhere((B >= 1.0 - 1e-12) & (fl.solid == 0))
    part = np.argwhere((B > 0.2) & (B < 0.8) & (fl.solid == 0))
    assert len(inside) and len(part), "no node inside or partly covered in the last step's map"
    node, pnode = (tuple(int(x) for x in a[0]) for a in (inside, part))
    _scale_node(fl, node, 1.9)
    tr.mass0 = None          # the scaling adds mass: the drift check reads from here on
    tr._full_check()
    _scale_node(fl, pnode, 1.9)
    tr.mass0 = None
    with pytest.raises(_Failed) as exc:
        tr._full_check()
    msg = str(exc.value)
    assert f"at node {pnode}" in msg and msg.endswith("partly covered by a particle"), msg
    _scale_node(fl, pnode, 1 / 1.9)
    _scale_node(fl, node, -0.1 / 1.9)
    tr.mass0 = None
    with pytest.raises(_Failed) as exc:
        tr._full_check()
    msg = str(exc.value)
    assert f"at node {node}" in msg and "not positive" in msg, msg
    assert msg.endswith(health.psm_node_context(1.0)), msg
    assert health.psm_node_context(0.3).endswith("partly covered by a particle")
    assert health.psm_node_context(0.0).endswith("no particle")
