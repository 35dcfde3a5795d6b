"""Arch census (solver.trial.arch) on configurations whose arch is known by construction, and on
a trial that clogs at once (its record carries arch_n)."""
import math

import numpy as np
import pytest

from solver.trial.arch import arch_census

d = 1.0
R = 0.5
H = 6.0          # spanwise period
V = 1.0          # <v>


def _census(pos, vel=None, x_hi=1.8, boxes=()):
    pos = np.asarray(pos, float)
    vel = np.zeros_like(pos) if vel is None else np.asarray(vel, float)
    return arch_census(pos, vel, R, x_lo=0.0, x_hi=x_hi, h=H, boxes=np.asarray(boxes, float),
                       v_ref=V)


def test_two_particle_arch_across_w_1p8():
    # wall-riding spheres at x = R and x = w - R (0.8 d apart in x) touch at a z offset of 0.6 d
    r = _census([[0.5, 3.0, 5.0], [1.3, 3.0, 5.6]])
    assert r["n"] == 2 and r["set_size"] == 2 and r["n_spanning_sets"] == 1
    assert r["z_d"] == pytest.approx(5.3)


def test_three_particle_arch_across_2p6_and_extra_particles_do_not_lengthen_it():
    chain = [[0.5, 3.0, 5.0], [1.3, 3.0, 5.6], [2.1, 3.0, 5.0]]
    pile = [[0.5, 3.0, 4.0], [1.3, 3.0, 4.6]]            # stationary, in contact behind it
    r = _census(chain + pile, x_hi=2.6)
    assert r["n"] == 3 and r["set_size"] == 5


def test_a_moving_particle_breaks_the_chain():
    pos = [[0.5, 3.0, 5.0], [1.3, 3.0, 5.6], [2.1, 3.0, 5.0]]
    vel = [[0, 0, 0], [0, 0, 0.5 * V], [0, 0, 0]]             # the middle one still moves
    r = _census(pos, vel, x_hi=2.6)
    assert r["n"] == 0 and r["n_spanning_sets"] == 0 and r["n_stationary"] == 2


def test_contact_through_the_periodic_y_boundary():
    r = _census([[0.5, 0.1, 5.0], [1.3, H - 0.5, 5.0]])      # 0.6 d apart in y across the seam
    assert r["n"] == 2


def test_ridge_faces_count_as_walls_and_the_most_downstream_arch_is_taken():
    a = 1.0 / 6.0
    box = [[0.0, a, 0.0, H, 9.5, 10.5]]                    # one ridge on the lower wall
    up_arch = [[0.5, 3.0, 5.0], [1.3, 3.0, 5.6]]           # on the recessed planes, upstream
    # downstream: a sphere on top of the ridge (clear of the lower plane by a/d = 0.17) and one
    # on the upper plane touching it (x 0.633 d apart, so z 0.774 d apart)
    dz = math.sqrt(1.0 - (1.3 - (a + 0.5)) ** 2)
    ridge_arch = [[a + 0.5, 3.0, 10.0], [1.3, 3.0, 10.0 + dz]]
    r = _census(up_arch + ridge_arch, boxes=box)
    assert r["n_spanning_sets"] == 2 and r["n"] == 2
    assert r["z_d"] == pytest.approx(10.0 + dz / 2)
    r = _census(up_arch + ridge_arch)                       # without the ridge: not an arch
    assert r["n_spanning_sets"] == 1 and r["z_d"] == pytest.approx(5.3)


def test_clogged_trial_record_carries_the_arch():
    from solver.trial.run import Scene, run_trial
    sc = Scene(w_d=1.05, phi=0.3, St=0.3, resolution=6, h_d=4.0, l_d=8.0, ridge_count=1,
               stop_D=20.0, clog_window_d=5.0)
    r = run_trial(sc, 1)
    assert r.clogged
    rec = r.as_record()
    # aperture w − a < d: the first particle wedges between the two ridge tips on its own
    assert rec["arch_n"] >= 1 and rec["arch"]["set_size"] >= rec["arch_n"]
    assert math.isfinite(rec["arch"]["z_d"])
    # the arch timeline saw the wedge form and still standing at the end
    tl = rec["arches"]
    assert tl["observations"] >= 1 and tl["formed"] >= 1 and tl["open_at_end"] >= 1
    assert tl["formed"] == tl["broken"] + tl["open_at_end"] == len(tl["arches"])
