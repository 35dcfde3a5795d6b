"""Exact Stokes-flow references for figure 3(b) (two equal spheres approaching along their line of
centres), unbounded and in a periodic box. Dimensionless unless a name says otherwise.

- :func:`two_sphere_approach_lambda`: Maude (1961) / Brenner (1961) bispherical-coordinate series
  for the drag on each of two equal spheres moving toward each other at equal speed U,
  F = 6πμaU λ (the flow is symmetric about the mid-plane, which is therefore a shear-free plane:
  Brenner's "free surface" case).
- :func:`periodic_stokeslet_xx`: the xx component of the periodic Stokeslet of a rectangular box
  with zero mean flow (Hasimoto 1959), by Ewald summation; its regular part at r = 0 gives the
  periodic-array drag of one sphere (:func:`periodic_drag_factor`) and, with the partner's
  images, the box correction of the pair (:func:`pair_force_in_box`), both at point-force
  (leading) order in a/L.

Checked (tests/test_coupled_verification_theory.py) against the asymptotes λ → a/(2h) + (9/20)
ln(a/h) + O(1) (Jeffrey & Onishi 1984, X11A − X12A for equal spheres, h the surface gap), λ → 1 +
3a/(2ℓ) at large centre distance ℓ (one Stokeslet of the partner), ξ-independence of the Ewald
sum, and Hasimoto's cubic-array coefficient 1.7601 φ^{1/3}.
"""
from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.special import erfc


def two_sphere_approach_lambda(gap_over_a, tol=1e-13, n_max=200000):
    """λ(h/a) = F/(6πμaU) of each of two equal spheres (radius a) approaching each other, each at
    speed U, surface gap h (Maude 1961, Brenner 1961; Stimson & Jeffery bispherical coordinates):

        λ = (4/3) sinh α Σ_{n≥1} n(n+1)/((2n−1)(2n+3)) ·
            [ (4 cosh²((n+½)α) + (2n+1)² sinh²α) / (2 sinh((2n+1)α) − (2n+1) sinh 2α) − 1 ],

    cosh α = 1 + h/(2a) (distance centre–mid-plane over a). Each term is evaluated with the common
    factor e^{(2n+1)α} divided out (no overflow); summed until a term is below ``tol``·sum.
    Dimensionless."""
    e = float(gap_over_a)
    if not e > 0.0:
        raise ValueError("gap_over_a must be > 0")
    alpha = math.acosh(1.0 + 0.5 * e)
    sa, s2a = math.sinh(alpha), math.sinh(2.0 * alpha)
    total = 0.0
    for n in range(1, n_max):
        m = 2 * n + 1
        x = m * alpha
        q = math.exp(-x)
        # 4cosh²(x/2) = 2cosh x + 2; divide numerator and denominator by e^x / 1
        num = 1.0 + q * q + 2.0 * q + m * m * sa * sa * q
        den = 1.0 - q * q - m * s2a * q
        term = n * (n + 1.0) / ((2 * n - 1.0) * (2 * n + 3.0)) * (num / den - 1.0)
        total += term
        if n > 3 and abs(term) <= tol * abs(total):
            break
    return 4.0 / 3.0 * sa * total


def _ewald_real_xx(r_vec, xi):
    """xx component of the real-space Ewald part (Hasimoto splitting) of 8πμ·G at separations
    ``r_vec`` (…, 3): (erfc(ξr)/r − 2ξ/√π e^{−ξ²r²}) + x̂² (erfc(ξr)/r + 2ξ/√π e^{−ξ²r²})."""
    r = np.linalg.norm(r_vec, axis=-1)
    g = 2.0 * xi / math.sqrt(math.pi) * np.exp(-(xi * r) ** 2)
    ec = erfc(xi * r) / r
    cx2 = (r_vec[..., 0] / r) ** 2
    return (ec - g) + cx2 * (ec + g)


def periodic_stokeslet_xx(r, box, xi=None, n_real=4, n_recip=None, regular_at_zero=False):
    """x-velocity at displacement ``r`` (length-3, units of length) due to a unit x-force at the
    origin and all its periodic images in a box ``box`` = (Lx, Ly, Lz), with zero mean flow
    (the k = 0 mode removed: the backflow/pressure gradient balancing the net force, Hasimoto 1959);
    times μ (so the result has units 1/length; divide by μ for m s⁻¹ N⁻¹).

    Ewald split with Hasimoto's factor (1 + k²/4ξ²) e^{−k²/4ξ²}: real part
    (1/8π)[(erfc(ξr)/r − 2ξ/√π e^{−ξ²r²}) I + (erfc(ξr)/r + 2ξ/√π e^{−ξ²r²}) r̂r̂] summed over
    images |n| ≤ ``n_real`` cells, reciprocal part (1/V) Σ_{k≠0} (1 − k_x²/k²)(1 + k²/4ξ²)
    e^{−k²/4ξ²} cos(k·r)/k². ``regular_at_zero``: return lim_{r→0} (G_p − G_Oseen) (the image
    field at the force itself; ``r`` ignored), the self term being −ξ/(2π^{3/2})."""
    L = np.asarray(box, float)
    V = float(np.prod(L))
    if xi is None:
        xi = math.sqrt(math.pi) / V ** (1.0 / 3.0)
    r = np.zeros(3) if regular_at_zero else np.asarray(r, float)
    # real space
    rng = range(-n_real, n_real + 1)
    cells = np.array(list(itertools.product(rng, rng, rng)), float) * L
    d = r[None, :] + cells
    if regular_at_zero:
        d = d[np.any(cells != 0.0, axis=1)]
    real = float(np.sum(_ewald_real_xx(d, xi))) / (8.0 * math.pi)
    if regular_at_zero:
        real += -xi / (2.0 * math.pi ** 1.5)
    # reciprocal space: e^{−k²/4ξ²} below 1e-16 beyond k = 12ξ
    kmax = 12.0 * xi
    nk = n_recip or [int(math.ceil(kmax * Li / (2 * math.pi))) for Li in L]
    nk = [nk] * 3 if np.isscalar(nk) else nk
    ks = [2 * math.pi * np.arange(-m, m + 1) / Li for m, Li in zip(nk, L)]
    kx, ky, kz = np.meshgrid(*ks, indexing="ij")
    k2 = kx * kx + ky * ky + kz * kz
    zero = k2 == 0.0
    k2[zero] = 1.0
    w = (1.0 - kx * kx / k2) * (1.0 + k2 / (4 * xi * xi)) * np.exp(-k2 / (4 * xi * xi)) / k2
    w[zero] = 0.0
    recip = float(np.sum(w * np.cos(kx * r[0] + ky * r[1] + kz * r[2]))) / V
    return real + recip


def oseen_xx(r):
    """xx component of μ·(Oseen tensor) (1/8π)(I + r̂r̂)/r at displacement ``r`` (1/length)."""
    r = np.asarray(r, float)
    rn = float(np.linalg.norm(r))
    return (1.0 + (r[0] / rn) ** 2) / (8.0 * math.pi * rn)


def periodic_drag_factor(a, box, **kw):
    """F_box/F_St of one sphere (radius a) translating along x in a periodic box ``box`` with zero
    mean flow, at point-force order: 1/(1 + 6πa·K_self), K_self = μ·lim(G_p − G_Oseen)_xx at 0
    (Hasimoto 1959: 1/(1 − 1.7601 φ^{1/3}) for a cube). Dimensionless."""
    k_s = 6.0 * math.pi * a * periodic_stokeslet_xx(None, box, regular_at_zero=True, **kw)
    return 1.0 / (1.0 + k_s)


def pair_force_in_box(gap, a, box, **kw):
    """F/(6πμaU) on each of two equal spheres approaching each other at ±U along x, centres ℓ =
    2a + ``gap`` apart, in a periodic box with zero mean flow: the exact pair resistance λ
    (:func:`two_sphere_approach_lambda`) with the images' flow at the sphere centres added as an
    ambient velocity w (point forces, leading order in a/L): F = 6πμaλ(U − w), w = (K_self −
    K_partner) F/μ, K_partner = μ(G_p − G_Oseen)_xx at ℓ x̂ (the partner itself is in λ), so
    F/(6πμaU) = λ/(1 + λ·6πa(K_self − K_partner)). Dimensionless."""
    lam = two_sphere_approach_lambda(gap / a)
    ell = 2.0 * a + gap
    k_s = periodic_stokeslet_xx(None, box, regular_at_zero=True, **kw)
    k_p = periodic_stokeslet_xx([ell, 0.0, 0.0], box, **kw) - oseen_xx([ell, 0.0, 0.0])
    return lam / (1.0 + lam * 6.0 * math.pi * a * (k_s - k_p))


def hydrodynamic_radius(box_drag_ratio, a, box, **kw):
    """Radius a_h (units of ``a``) of the smooth sphere whose periodic-array drag equals a measured
    one: solves F_box/(6πμaU) = ``box_drag_ratio`` = a_h/a · :func:`periodic_drag_factor`(a_h) for
    a_h in (0.5a, 1.5a) (bisection to 1e-12 a). Used to read a PSM sphere's hydrodynamic size off
    the single-sphere run of figure 3(b)."""
    def g(ah):
        return ah / a * periodic_drag_factor(ah, box, **kw) - box_drag_ratio
    lo, hi = 0.5 * a, 1.5 * a
    if g(lo) > 0 or g(hi) < 0:
        raise ValueError("box_drag_ratio outside the range of radii 0.5a–1.5a")
    while hi - lo > 1e-12 * a:
        mid = 0.5 * (lo + hi)
        if g(mid) > 0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)
