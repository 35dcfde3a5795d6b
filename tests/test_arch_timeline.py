"""The arch timeline (solver.trial.arch_track): matching arches across observations (formation,
lifetime, break, the periodic y seam), the break cause from the Coulomb utilisation of the chain's
contacts against its analytic value, and the checkpoint round trip."""
import math

import numpy as np
import pytest

from solver.dem.materials import Material
from solver.dem.state import EMPTY, LOWER_PLANE
from solver.trial.arch_track import ArchTimeline, SLIDING_U, coulomb_utilisation

R = 0.5
H = 6.0


def _arch(z, y=3.0, n=2, u=0.5):
    return {"z": z, "y": y, "n": n, "u": u}


def test_arches_are_matched_formed_and_broken_with_their_cause():
    tl = ArchTimeline(d=1.0, h=H)
    tl.observe(0.0, [_arch(5.0)])
    tl.observe(0.25, [_arch(5.1, u=1.0), _arch(10.0, y=0.1, n=3)])
    tl.observe(0.50, [_arch(10.0, y=H - 0.1, n=3, u=0.2)])   # 5.1 broke; 10 across the y seam
    tl.observe(0.75, [_arch(10.05, y=0.0, n=3, u=0.3), _arch(12.0, u=0.4)])
    tl.observe(1.00, [_arch(12.0, u=0.4)])                     # 10 broke below the limit
    s = tl.summary()
    assert s["observations"] == 5 and s["max_spanning"] == 2
    assert (s["formed"], s["broken"], s["open_at_end"]) == (3, 2, 1)
    assert s["broke_at_coulomb_limit"] == 1 and s["broke_below_coulomb_limit"] == 1
    assert s["lifetime_D_median"] == pytest.approx((0.5 + 0.75) / 2)
    assert s["lifetime_D_max"] == pytest.approx(0.75)
    first = s["arches"][0]
    assert first["D_formed"] == 0.0 and first["D_broken"] == 0.5 and first["u_max"] == 1.0
    assert [a["n"] for a in s["arches"]] == [2, 3, 2]
    assert math.isnan(s["arches"][-1]["D_broken"])


def test_a_break_is_in_place_when_the_chain_positions_stay_occupied_else_moved():
    """The break's mode from the live particles at the observation that misses the arch:
    positions still occupied within STAY_D d (minimum image in y) is in place, a chain position
    left empty is moved with its distance; without positions the mode is unknown."""
    from solver.trial.arch_track import STAY_D
    chain = np.array([[0.4, 0.05, 5.0], [1.4, 5.9, 5.3]])
    tl = ArchTimeline(d=1.0, h=H)
    tl.observe(0.0, [dict(_arch(5.0), pos=chain), dict(_arch(9.0), pos=chain + [0, 0, 4.0])])
    nudged = np.vstack([chain + [0.0, -0.1, 0.05], chain + [0, 0, 4.0]])   # across the y seam
    nudged[3] += [0.0, 0.0, 0.6]                                         # one of arch 2 moved on
    tl.observe(0.25, [], positions=nudged)
    tl.observe(0.5, [_arch(12.0)])
    tl.observe(0.75, [])                                                 # no positions given
    s = tl.summary()
    assert (s["broke_in_place"], s["broke_moved"], s["broke_mode_unknown"]) == (1, 1, 1)
    by_z = {round(a["z_d"]): a["moved_d"] for a in s["arches"]}
    assert by_z[5] == pytest.approx(math.hypot(0.1, 0.05)) and by_z[5] <= STAY_D
    assert by_z[9] == pytest.approx(0.6)
    assert math.isnan(by_z[12])
    assert all("pos" not in a for a in tl.state_dict()["closed"])       # not carried once broken


def test_an_arch_that_moves_more_than_the_match_distance_is_a_new_one():
    tl = ArchTimeline(d=1.0, h=H)
    tl.observe(0.0, [_arch(5.0)])
    tl.observe(0.25, [_arch(5.6)])
    s = tl.summary()
    assert (s["formed"], s["broken"], s["open_at_end"]) == (2, 1, 1)


def test_checkpoint_round_trip_continues_the_same_timeline():
    a, b = ArchTimeline(1.0, H), ArchTimeline(1.0, H)
    a.observe(0.0, [_arch(5.0)])
    b.load_state_dict(a.state_dict())
    for t in (a, b):
        t.observe(0.25, [_arch(8.0)])
    import json                          # NaN-aware: the coverage is NaN without members
    assert json.dumps(a.summary(), sort_keys=True) == json.dumps(b.summary(), sort_keys=True)


def test_coulomb_utilisation_of_a_pair_and_a_wall_contact():
    m = Material()
    delta, xi = 1e-3, 2e-5
    pos = np.array([[0.5 - 0.1, 3.0, 5.0], [0.5 - 0.1, 3.0, 5.0 + 2 * R - delta]])
    part = np.full((2, 4), EMPTY, np.int64)
    hx = np.zeros((2, 4, 3))
    part[0, 0], hx[0, 0] = 1, [0.0, xi, 0.0]                  # pair contact, spring ξ
    part[0, 1], hx[0, 1] = LOWER_PLANE, [0.0, 0.0, 3 * xi]     # wall contact, δ_w = 0.1
    kw = dict(x_lo=0.0, x_hi=1.8, h=H, boxes=np.zeros((0, 6)), y_eff=m.y_eff, g_eff=m.g_eff)
    pair = 6 * m.g_eff * xi / (m.friction * m.y_eff * delta)
    wall = 6 * m.g_eff * 3 * xi / (m.friction * m.y_eff * 0.1)
    u = coulomb_utilisation([0, 1], pos, part, hx, R, mu=m.friction, **kw)
    assert u == pytest.approx(max(pair, wall), rel=1e-9)
    # |F_t| = k_t|ξ| against μ k_n δ with the contact law's stiffnesses (solver.dem.contact)
    sq = math.sqrt(0.5 * R * delta)
    assert pair == pytest.approx(8 * m.g_eff * sq * xi / (m.friction * 4 / 3 * m.y_eff * sq * delta))
    # a partner outside the chain does not count; a chain with no loaded contact gives NaN
    assert math.isnan(coulomb_utilisation([0], pos, part[:, :1], hx[:, :1], R, mu=1.0, **kw))
    assert coulomb_utilisation([0], pos, part, hx, R, mu=0.5, **kw) == pytest.approx(2 * wall)
    assert SLIDING_U < 1.0


def test_span_cover_is_the_union_of_the_particles_extents_around_the_period():
    """2R = 1 on a period of 10: one particle covers 0.1; two touching 0.2; overlapping ones count
    once; intervals across the seam wrap; a full row closes the period."""
    from solver.trial.arch_track import span_cover
    assert span_cover([], 0.5, 10.0) == 0.0
    assert span_cover([3.0], 0.5, 10.0) == pytest.approx(0.1, abs=1e-15)
    assert span_cover([3.0, 4.0], 0.5, 10.0) == pytest.approx(0.2, abs=1e-15)
    assert span_cover([3.0, 3.5], 0.5, 10.0) == pytest.approx(0.15, abs=1e-15)
    assert span_cover([9.8, 0.3], 0.5, 10.0) == pytest.approx(0.15, abs=1e-15)
    assert span_cover(np.arange(10) + 0.5, 0.5, 10.0) == pytest.approx(1.0, abs=1e-15)


def test_timeline_keeps_the_largest_coverage_of_one_place_and_its_mean():
    """Arches within 1 d in z are one place (their members' extents join); arches farther apart
    are two places; the record keeps the largest place's coverage, when, where, and its mean over
    the observations; a checkpoint carries it."""
    D = 1.0
    tl = ArchTimeline(D, H)
    a = dict(_arch(5.0), members_y=np.array([1.0, 2.0]))
    b = dict(_arch(5.5, y=3.0), members_y=np.array([3.0]))          # same place as a: 3/6
    c = dict(_arch(12.0), members_y=np.array([2.5, 3.5, 4.5, 5.5]))  # another place: 4/6
    tl.observe(0.0, [a])
    tl.observe(0.25, [a, b, c])
    tl.observe(0.5, [])
    s = tl.summary()
    R = 0.5 * D
    assert s["span_cover_max"] == pytest.approx(span_cover_ref([2.5, 3.5, 4.5, 5.5], R), abs=1e-4)
    assert s["span_cover_max"] == pytest.approx(4 / 6, rel=1e-12)
    assert s["span_cover_max_D"] == 0.25 and s["span_cover_max_z_d"] == pytest.approx(12.0 / D)
    first = span_cover_ref([1.0, 2.0], R)
    assert first == pytest.approx(2 / 6, abs=1e-4)
    assert s["span_cover_mean"] == pytest.approx((2 / 6 + 4 / 6 + 0.0) / 3, rel=1e-12)
    t = ArchTimeline(D, H)
    t.load_state_dict(tl.state_dict())
    assert t.summary()["span_cover_max"] == s["span_cover_max"]


def span_cover_ref(y, R):
    """Brute force: the fraction of 100 000 points of [0, H) within R of some y."""
    g = (np.arange(100000) + 0.5) * H / 100000
    d = np.abs(g[:, None] - np.asarray(y)[None, :])
    d = np.minimum(d, H - d)
    return float((d.min(axis=1) <= R).mean())


def test_a_standing_arch_outlives_in_place_breaks_and_fails_when_a_particle_moves():
    """Standing arches: an arch that the census loses while its chain positions stay occupied
    still stands, and the arch seen there again is the same one; it fails when an observation
    finds one of its positions empty, with its lifetime from formation. The census counts are
    unchanged by it."""
    tl = ArchTimeline(d=1.0, h=H)
    chain = np.array([[0.5, 3.0, 5.0], [1.5, 3.0, 5.0]])
    other = np.array([[0.5, 1.0, 9.0]])
    arch = dict(_arch(5.0), pos=chain)
    tl.observe(0.0, [arch], positions=np.vstack([chain, other]))
    tl.observe(0.25, [], positions=np.vstack([chain, other]))          # lost in place: stands
    tl.observe(0.5, [arch], positions=np.vstack([chain, other]))       # seen again: the same
    tl.observe(0.75, [], positions=np.vstack([chain + [0, 0, 0.1], other]))  # crept 0.1 d: stands
    s = tl.summary()
    assert (s["formed"], s["broken"], s["broke_in_place"]) == (2, 2, 2)
    assert (s["standing_formed"], s["standing_failed"], s["standing_at_end"]) == (1, 0, 1)
    assert s["standing_age_D_max_at_end"] == 0.75
    tl.observe(1.0, [], positions=np.vstack([chain[:1], other]))       # one particle gone
    s = tl.summary()
    assert (s["standing_formed"], s["standing_failed"], s["standing_at_end"]) == (1, 1, 0)
    assert s["standing_lifetime_D_median"] == 1.0
    import json
    t = ArchTimeline(d=1.0, h=H)
    t.load_state_dict(tl.state_dict())
    assert json.dumps(t.summary(), sort_keys=True) == json.dumps(s, sort_keys=True)
