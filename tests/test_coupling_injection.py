"""Random non-overlapping injection keeping φ̄ in z ∈ [l/10, l/5]."""
import math

import numpy as np
import pytest

from solver.trial.injection import (PHI_CAP, InjectionRegion, inject, region_solid_fraction,
                                       sphere_volume_in_slab)
from solver.errors import ParameterError

R = 0.5                      # lengths in units of d
VP = 4.0 / 3.0 * math.pi * R ** 3


def _region(w=1.8, a=0.1, h=15.0, l=20.0):
    # ridge 0 of the default cell is centred at z = pitch/2 = 2d, 1 d long: it intrudes into [2, 4]
    ridges = np.array([[-0.1, a, 0.0, h, 1.5, 2.5], [w, w + a + 0.1, 0.0, h, 1.5, 2.5],
                       [-0.1, a, 0.0, h, 5.5, 6.5], [w, w + a + 0.1, 0.0, h, 5.5, 6.5]])
    return InjectionRegion.channel(w, a, h, l, ridges)


def _check_valid(pos, reg, clearance=0.0):
    """Every pair ≥ 2R + c apart (minimum image in y), inside the walls, clear of every ridge."""
    tol = 1e-12
    d = pos[:, None, :] - pos[None, :, :]
    d[..., 1] -= reg.h * np.round(d[..., 1] / reg.h)
    dist = np.sqrt((d ** 2).sum(-1)) + np.eye(len(pos)) * 1e9
    assert dist.min() >= 2 * R + clearance - tol
    assert pos[:, 0].min() >= reg.x_lo + R + clearance - tol
    assert pos[:, 0].max() <= reg.x_hi - R - clearance + tol
    for b in reg.obstacles:
        for s in (-reg.h, 0.0, reg.h):
            q = pos + [0.0, s, 0.0]
            gap = np.sqrt(sum(np.maximum(np.maximum(b[2 * k] - q[:, k], q[:, k] - b[2 * k + 1]), 0) ** 2
                              for k in range(3)))
            assert gap.min() >= R + clearance - tol
    return dist


@pytest.mark.parametrize("w,phi", [(1.8, 0.02), (1.8, 0.1), (1.8, 0.2), (1.8, 0.3), (2.4, 0.36)])
def test_fresh_fill_reaches_target_within_half_a_particle(w, phi):
    """|φ̄_achieved − φ̄| ≤ ½ V_p / V_region (≈ 0.0047 at w/d = 1.8) and the state is valid.

    (A fresh fill to the 0.36 cap at w/d = 1.8 with a ridge in the slab is at the random-sequential-
    addition jamming edge: 5 of 8 seeds reach 0.359, 3 jam at 0.33–0.34 — reported as saturated.)"""
    reg = _region(w=w)
    res = inject(np.zeros((0, 3)), R, reg, phi, np.random.default_rng(42))
    assert not res.saturated
    assert abs(res.phi_achieved - phi) <= 0.5 * VP / reg.volume + 1e-12
    assert res.phi_achieved == pytest.approx(region_solid_fraction(res.positions, R, reg), abs=1e-15)
    assert res.n_inserted == round(phi * reg.volume / VP)
    assert np.all((res.positions[:, 2] >= reg.z_lo) & (res.positions[:, 2] < reg.z_hi))
    if res.n_inserted > 1:
        _check_valid(res.positions, reg)


def test_exact_count_option():
    """count='exact': the achieved φ̄ (exact in-slab volume) is within half a particle too."""
    reg = _region(w=2.4)
    res = inject(np.zeros((0, 3)), R, reg, 0.2, np.random.default_rng(1), count="exact")
    assert abs(res.phi_achieved - 0.2) <= 0.5 * VP / reg.volume + 1e-12
    assert res.phi_achieved == pytest.approx(
        region_solid_fraction(res.positions, R, reg, count="exact"), rel=1e-12)
    _check_valid(res.positions, reg)


def test_periodic_y_overlap_checked():
    """Short periodic height (h = 3d) at φ̄ = 0.3: particles sit close across y = 0/h (raw y
    distance > h − 2R with minimum-image distance < 2.5R happens) yet never overlap."""
    reg = _region(w=2.4, h=3.0)
    res = inject(np.zeros((0, 3)), R, reg, 0.3, np.random.default_rng(3))
    dist = _check_valid(res.positions, reg)
    raw_dy = np.abs(res.positions[:, None, 1] - res.positions[None, :, 1])
    across = (raw_dy > reg.h - 2 * R) & (dist < 2.5 * R)
    assert across.any()


def test_top_up_respects_existing_particles_and_clearance():
    """Move half of a fill out of the region, top up: φ̄ restored, new ones clear of old ones by
    ≥ 2R + c, with walls and ridges too (c = 0.02 d)."""
    reg = _region()
    rng = np.random.default_rng(9)
    first = inject(np.zeros((0, 3)), R, reg, 0.2, rng, clearance=0.02).positions
    moved = first.copy()
    moved[::2, 2] += 2.5                       # drift downstream, out of [2, 4]
    phi_mid = region_solid_fraction(moved, R, reg)
    assert phi_mid < 0.15
    res = inject(moved, R, reg, 0.2, rng, clearance=0.02)
    assert res.phi_before == pytest.approx(phi_mid)
    assert abs(res.phi_achieved - 0.2) <= 0.5 * VP / reg.volume + 1e-12
    _check_valid(res.positions, reg, clearance=0.02)          # walls, ridges, each other
    allp = np.concatenate([moved, res.positions])
    d = res.positions[:, None, :] - moved[None, :, :]
    d[..., 1] -= reg.h * np.round(d[..., 1] / reg.h)
    assert np.sqrt((d ** 2).sum(-1)).min() >= 2 * R + 0.02 - 1e-12   # clear of the old ones
    assert inject(allp, R, reg, 0.2, rng).n_inserted == 0


def test_seeded_reproducible_and_seed_dependent():
    """Same seed → bit-identical positions and Generator state afterwards; other seed → differs."""
    reg = _region()
    g1, g2 = np.random.default_rng(123), np.random.default_rng(123)
    a = inject(np.zeros((0, 3)), R, reg, 0.25, g1)
    b = inject(np.zeros((0, 3)), R, reg, 0.25, g2)
    assert np.array_equal(a.positions, b.positions) and a.attempts == b.attempts
    assert g1.bit_generator.state == g2.bit_generator.state
    c = inject(np.zeros((0, 3)), R, reg, 0.25, np.random.default_rng(124))
    assert not np.array_equal(a.positions[: len(c.positions)], c.positions[: len(a.positions)])


def test_refuses_above_cap():
    reg = _region()
    for bad in (PHI_CAP + 0.01, 0.5, -0.01, float("nan")):
        with pytest.raises(ParameterError) as e:
            inject(np.zeros((0, 3)), R, reg, bad, np.random.default_rng(0))
        assert e.value.field == "phi"
    inject(np.zeros((0, 3)), R, reg, PHI_CAP, np.random.default_rng(0))   # the cap itself is allowed


def test_saturation_reported_not_looped():
    """A bounded attempt budget near the cap stops and reports: saturated, message, attempts ≤
    budget, φ̄ below target."""
    reg = _region()
    res = inject(np.zeros((0, 3)), R, reg, 0.36, np.random.default_rng(0), max_attempts=300)
    assert res.saturated and res.attempts <= 300
    assert res.phi_achieved < 0.36 - 0.5 * VP / reg.volume
    assert "nearly full" in res.message
    _check_valid(res.positions, reg)


def test_channel_too_narrow_raises():
    with pytest.raises(ParameterError) as e:
        inject(np.zeros((0, 3)), R, InjectionRegion.channel(0.9, 0.05, 15, 20), 0.1,
               np.random.default_rng(0))
    assert e.value.field == "w"


def test_slab_volume_and_region_volume():
    """Spherical-segment volume: whole sphere 4/3πR³, centred on the edge ½, against a midpoint
    quadrature (rel 1e-6); region volume = (w + a) h l/10 − ridge part inside [l/10, l/5]."""
    assert sphere_volume_in_slab(3.0, R, 2.0, 4.0) == pytest.approx(VP, rel=1e-14)
    assert sphere_volume_in_slab(2.0, R, 2.0, 4.0) == pytest.approx(VP / 2, rel=1e-14)
    assert sphere_volume_in_slab(0.0, R, 2.0, 4.0) == 0.0
    z = 1.8
    t = np.linspace(2.0 - z, R, 200001)
    tm = 0.5 * (t[1:] + t[:-1])
    quad = np.sum(math.pi * (R * R - tm ** 2) * np.diff(t))
    assert sphere_volume_in_slab(z, R, 2.0, 4.0) == pytest.approx(quad, rel=1e-6)
    reg = _region()
    assert reg.volume == pytest.approx(1.9 * 15 * 2 - 2 * 0.1 * 15 * 0.5, rel=1e-14)
