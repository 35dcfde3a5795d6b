"""D̄ (3.1), exit time stamps, series and the clog criterion on synthetic particle histories.

Synthetic histories: a kinematic channel in units d = 1, ⟨v⟩_ref = 1, l = 20, δt = 0.05.
Particles are injected at z ∈ [2, 4], move downstream at speed v, exit at z ≥ 20. A "barrier" at
z_b (an arch) active over [t_on, t_off) stops every particle that reaches its face (the face moves
upstream by 0.05 per stopped particle, a growing bed; injection stops once the bed reaches the
injection region); particles already downstream flush out.
Default criterion: W = 20 d/⟨v⟩, δ = 1 d, v_stop = 0.01 ⟨v⟩.
"""
import math

import numpy as np
import pytest

from solver.trial.checkpoint import dumps, loads
from solver.trial.progress import (CLOGGED, FLOWING, STALLED, ClogCriterion, TrialProgress,
                                      moving_mean_velocity)
from solver.errors import ParameterError

L, DT = 20.0, 0.05
BED = 0.05        # bed growth upstream per stopped particle (≈ 30 particles per d of bed)


class Channel:
    def __init__(self, seed=0, v=1.0, inject_every=1.0, barrier=None, attached=()):
        self.rng = np.random.default_rng(seed)
        self.v, self.every = v, inject_every
        self.barrier = barrier            # (z_b, t_on, t_off)
        self.z = np.array(list(attached), dtype=float)
        self.fixed = np.ones(len(self.z), dtype=bool)   # attached: never move
        self.stopped = np.zeros(len(self.z), dtype=bool)
        self.next_inject = 0.0
        self.n_bed = 0

    def advance(self, t):
        """One step ending at t; returns (exit times, z, vel)."""
        active = self.barrier is not None and self.barrier[1] <= t < self.barrier[2]
        full = active and self.barrier[0] - BED * self.n_bed <= 4.0     # bed reached the region
        if t >= self.next_inject and not full:
            self.z = np.append(self.z, 2.0 + 2.0 * self.rng.random())
            self.fixed = np.append(self.fixed, False)
            self.stopped = np.append(self.stopped, False)
            self.next_inject += self.every
        if self.barrier is not None and not active and t >= self.barrier[2]:
            self.stopped[:] = False
            self.n_bed = 0
        free = ~self.fixed & ~self.stopped
        z_new = self.z + np.where(free, self.v * DT, 0.0)
        if active:
            face = self.barrier[0] - BED * self.n_bed
            hit = free & (self.z < self.barrier[0]) & (z_new >= face)
            for i in np.flatnonzero(hit):
                z_new[i] = self.barrier[0] - BED * self.n_bed
                self.stopped[i] = True
                self.n_bed += 1
        self.z = z_new
        out = self.z >= L
        exits = t - (self.z[out] - L) / self.v
        self.z, self.fixed, self.stopped = self.z[~out], self.fixed[~out], self.stopped[~out]
        vel = np.zeros((len(self.z), 3))
        moving = ~self.fixed & ~self.stopped
        vel[:, 2] = np.where(moving, self.v, 1e-5 * self.rng.standard_normal(len(self.z)))
        vel[:, 0] = 1e-6 * self.rng.standard_normal(len(self.z))
        return exits, self.z.copy(), vel


def run(ch, T, prog=None, from_step=0, stop_at_clog=True):
    prog = prog or TrialProgress(1.0, 1.0)
    for n in range(from_step, int(round(T / DT))):
        t = (n + 1) * DT
        exits, z, vel = ch.advance(t)
        prog.record_exits(exits)
        prog.step(t, DT, z, vel)
        if n % 20 == 0:
            prog.sample()
        if stop_at_clog and prog.clogged:
            break
    return prog


# --- D̄ ---------------------------------------------------------------------------------------
def test_distance_counts_only_moving_particles():
    """3 particles at v_z = 0.4 and 2 at rest (|v| ~ 1e-5 < v_stop = 0.01): ⟨v⟩ = 0.4 exactly, D̄
    after 1000 steps of δt = 0.05 = 1000·0.4·0.05/d (rel 1e-12); no particles → no advance."""
    p = TrialProgress(0.5, 1.0)
    vel = np.array([[0, 0, 0.4], [0.01, 0, 0.4], [0, -0.02, 0.4], [1e-5, 0, 0], [0, 0, -1e-5]])
    assert moving_mean_velocity(vel, 0.01) == (pytest.approx(0.4, rel=1e-15), 3)
    for n in range(1000):
        p.step((n + 1) * DT, DT, np.full(5, 10.0), vel)
    assert p.D == pytest.approx(1000 * 0.4 * DT / 0.5, rel=1e-12)
    D = p.D
    p.step(1000 * DT + DT, DT, np.zeros(0), np.zeros((0, 3)))
    assert p.D == D and p.v_mean == 0.0 and p.n_moving == 0


def test_free_flow_distance_and_exit_series():
    """Free flow at v = 1 for T = 100: D̄ ≈ T (all moving), exits time-stamped in order, one per
    injected particle that reached z = 20 (±1), cumulative count consistent with the series."""
    p = run(Channel(v=1.0), 100.0)
    assert p.D == pytest.approx(100.0, rel=2e-3)
    et = p.exit_times
    assert np.all(np.diff(et) >= 0) and len(et) == pytest.approx(100 - 17, abs=2)
    assert et[0] == pytest.approx(16.0 + 1.0, abs=2.1)           # entered at 2–4, first at 16–18
    s = p.series()
    assert np.array_equal(s["n_exits"], p.exit_count_at(s["t"]))
    assert p.state == STALLED or p.state == FLOWING
    assert p.outcome_at_stop() != "clogged"


# --- must clog --------------------------------------------------------------------------------
@pytest.mark.parametrize("seed", [0, 3])
def test_arch_mid_channel_clogs(seed):
    """Arch at z = 14 from t = 60: downstream particles flush out (last exit ≈ 65), upstream ones
    pile up. Must be classed clogged; t_clog between the arch and arch + 10 (measured 64.8–65.9
    over seeds 0–3); detection W later."""
    p = run(Channel(seed=seed, barrier=(14.0, 60.0, math.inf)), 300.0)
    assert p.clogged
    assert 60.0 <= p.t_clog <= 70.0
    assert p.t_detected == pytest.approx(p.t_clog + p.window, abs=2 * DT)
    assert p.exit_times.max() <= p.t_clog + DT
    assert p.D_clog == pytest.approx(p.t_clog, rel=0.05)         # v = 1 while flowing
    assert p.outcome_at_stop() == "clogged"
    rec = p.record_fields()
    assert rec["clogged"] and rec["t_clog"] == p.t_clog and rec["D_end"] == p.D
    assert set(rec["series"]) == {"t", "D", "exits", "v"}
    assert len(rec["series"]["t"]) == len(rec["series"]["exits"]) > 0


def test_immediate_clog_at_first_ridge_no_exit_ever():
    """Aperture below d: the first ridge downstream of the region (face z = 5.5) stops everything
    from t = 0. Clogged with no exit at all, detected within W + the front's settling (< 30)."""
    p = run(Channel(barrier=(5.5, 0.0, math.inf)), 300.0)
    assert p.clogged and p.n_exits == 0
    assert p.t_detected <= 30.0


def test_dense_slow_flow_then_clog():
    """Dense, slow suspension (v = 0.2, injection every 0.5) clogging at z = 18 at t = 150:
    not clogged before the arch, clogged after."""
    ch = Channel(v=0.2, inject_every=0.5, barrier=(18.0, 150.0, math.inf))
    p = run(ch, 150.0)
    assert not p.clogged
    p = run(ch, 400.0, prog=p, from_step=int(round(150.0 / DT)))
    assert p.clogged and p.t_clog >= 150.0


# --- must not clog ----------------------------------------------------------------------------
def test_slow_filling_transient_not_clogged():
    """v = 0.1: the first exit comes only after ≈ 170 (8.5 W) — the front advances, so no clog."""
    p = run(Channel(v=0.1), 400.0)
    assert not p.clogged
    assert p.exit_times.min() > 150.0


def test_sparse_suspension_not_clogged():
    """One particle every 45 time units: exit gaps of 45 > W and the channel is empty for long
    stretches; never clogged."""
    p = run(Channel(inject_every=45.0), 600.0)
    assert not p.clogged and p.n_exits >= 10
    assert np.diff(p.exit_times).min() > p.window


def test_wall_attached_particles_with_sparse_flow_not_clogged():
    """Three particles attached downstream (z = 15, 16, 17, at rest forever) keep the channel
    occupied; sparse flow (one every 30) passes them: exits 30 apart > W, not clogged."""
    p = run(Channel(inject_every=30.0, attached=(15.0, 16.0, 17.0)), 600.0)
    assert not p.clogged and p.n_exits >= 15 and p.n_present >= 3


def test_arch_that_breaks_before_the_window_not_clogged():
    """An arch at z = 14 holding from t = 60 to 75 (< W + settling): exits resume, not clogged."""
    p = run(Channel(barrier=(14.0, 60.0, 75.0)), 300.0)
    assert not p.clogged
    assert p.exit_count_at(300.0) > p.exit_count_at(80.0)


def test_moderately_slow_flow_not_clogged():
    """v = 0.08 (front speed above the δ/W = 0.05 resolution limit), sparse: not clogged; v = 0.03
    with no exit within W is classed stalled then clogged (the documented limit)."""
    assert not run(Channel(v=0.08, inject_every=10.0), 600.0).clogged
    assert run(Channel(v=0.03, inject_every=10.0), 600.0).clogged


# --- state machine mechanics, restart, errors --------------------------------------------------
def test_exit_resets_and_empty_channel_is_flowing():
    p = TrialProgress(1.0, 1.0, ClogCriterion(window_d=1.0))
    still = np.zeros((2, 3))
    p.step(0.1, 0.1, [5.0, 6.0], still)
    assert p.state == STALLED
    p.record_exits([0.15])
    p.step(0.2, 0.1, [5.0, 6.0], still)
    assert p.state == FLOWING
    p.step(0.3, 0.1, [], np.zeros((0, 3)))
    assert p.state == FLOWING
    for n in range(20):
        p.step(0.4 + 0.1 * n, 0.1, [5.0, 6.0], still)
    assert p.state == CLOGGED and p.t_clog == pytest.approx(0.4)
    p.record_exits([5.0])                   # clogged is absorbing
    p.step(5.0, 0.1, [5.0], still[:1])
    assert p.clogged


def test_checkpoint_restart_gives_identical_history():
    """Stop mid-trial (t = 70, during the arch's settling), serialise state_dict with
    checkpoint.dumps, restore, continue: outcome, t_clog, D̄, exits and series bit-identical."""
    ref = run(Channel(seed=5, barrier=(14.0, 60.0, math.inf)), 300.0)
    ch = Channel(seed=5, barrier=(14.0, 60.0, math.inf))
    half = run(ch, 70.0)
    blob = dumps({"progress": half.state_dict()})
    back = TrialProgress.from_state_dict(loads(blob)["progress"])
    done = run(ch, 300.0, prog=back, from_step=int(round(70.0 / DT)))
    assert done.clogged and ref.clogged
    for a in ("t_clog", "D_clog", "t_detected", "D", "n_steps"):
        assert getattr(done, a) == getattr(ref, a)
    assert np.array_equal(done.exit_times, ref.exit_times)
    for k, v in ref.series().items():
        assert np.array_equal(done.series()[k], v)


def test_bad_parameters():
    with pytest.raises(ParameterError):
        TrialProgress(0.0, 1.0)
    with pytest.raises(ParameterError):
        ClogCriterion(window_d=-1.0)
