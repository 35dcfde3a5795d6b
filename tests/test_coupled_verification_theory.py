"""Exact Stokes references of figure 3(b): solver/verification/stokes_pair.py (pure numerics, fast)."""
from __future__ import annotations

import math

import pytest

from solver.verification import coupled as C
from solver.verification import stokes_pair as S


def test_lambda_near_contact_asymptote():
    """λ → a/(2h) + (9/20) ln(a/h) + const (Jeffrey & Onishi 1984, X11A − X12A for equal
    spheres): the remainder is the same constant (1.346) at h/a = 1e-4 and 1e-3 to 1e-3, and
    λ·2h/a → 1 (at h/a = 1e-4 the log and constant terms add (0.45·9.2 + 1.35)·2h/a = 0.11 %;
    bound 0.2 %)."""
    rem = [S.two_sphere_approach_lambda(e) - 1 / (2 * e) - 0.45 * math.log(1 / e) for e in (1e-4, 1e-3)]
    assert rem[0] == pytest.approx(rem[1], abs=1e-3)
    assert 1.2 < rem[0] < 1.5
    assert S.two_sphere_approach_lambda(1e-4) * 2e-4 == pytest.approx(1.0, rel=2e-3)


def test_lambda_far_field():
    """λ → 1 + 3a/(2ℓ) + O((a/ℓ)²) (the partner's Stokeslet): at ℓ = 20a within 0.01, at ℓ = 200a
    within 1e-4."""
    for ell, tol in ((20.0, 1e-2), (200.0, 1e-4)):
        assert S.two_sphere_approach_lambda(ell - 2.0) == pytest.approx(1 + 1.5 / ell, abs=tol)


def test_hasimoto_cubic_array_and_ewald_independence():
    """Regular part of the periodic Stokeslet at 0 for a unit cube: 6π·K = −2.8373 (Hasimoto's
    1.7601 φ^{1/3} with φ = 4πa³/3), independent of the Ewald parameter ξ to 1e-10; the same at a
    displacement in a 10 × 5 × 5 box."""
    ks = [S.periodic_stokeslet_xx(None, (1, 1, 1), xi=xi, regular_at_zero=True) for xi in (2.0, 3.5, 5.0)]
    assert 6 * math.pi * ks[0] == pytest.approx(-1.7601 * (4 * math.pi / 3) ** (1 / 3), rel=1e-4)
    assert max(ks) - min(ks) < 1e-10
    g = [S.periodic_stokeslet_xx([2.2, 0.3, -0.4], (10, 5, 5), xi=xi) for xi in (0.3, 0.5, 0.8)]
    assert max(g) - min(g) < 1e-10


def test_pair_in_box_tends_to_unbounded():
    """The pair's box correction vanishes as the box grows (∝ 1/L at fixed gap): at L = 400a the
    pair force equals λ within 1 %, and one sphere's box factor is 1 within 1 %."""
    a, gap, box = 0.5, 0.1, (200.0, 200.0, 200.0)
    lam = S.two_sphere_approach_lambda(gap / a)
    assert S.pair_force_in_box(gap, a, box) == pytest.approx(lam, rel=1e-2)
    assert S.periodic_drag_factor(a, box) == pytest.approx(1.0, rel=1e-2)


def test_hydrodynamic_radius_inverts_box_drag():
    box = (10, 5, 5)
    ratio = 0.9 * S.periodic_drag_factor(0.45, box)
    assert S.hydrodynamic_radius(ratio, 0.5, box) == pytest.approx(0.45, rel=1e-9)


def test_stokes_plus_2_11_is_an_approximation_of_the_exact_pair_force():
    """The issue's reference without roughness, 1 + (d/4)/ζ (Stokes drag + (2.11) over the Stokes
    drag, ū = 2u), lies 22–28 % below the exact λ over ζ/d = 0.1–1 (numbers in the figure 3(b)
    docstring), and agrees with it only at the leading order as ζ → 0 (within 2 % at ζ/d = 1e-4)."""
    for zd in (0.1, 0.2, 0.5, 1.0):
        smooth = 1 + float(C.lubrication_force(2.0, zd * C.D, C.D, 0.0)) / C.stokes_drag(1.0)
        dev = smooth / S.two_sphere_approach_lambda(2 * zd) - 1
        assert -0.29 < dev < -0.21, (zd, dev)
    zd = 1e-4
    smooth = 1 + 0.25 / zd
    assert smooth == pytest.approx(S.two_sphere_approach_lambda(2 * zd), rel=0.02)
