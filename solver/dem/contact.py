"""Hertz normal + tangential-history contact with Coulomb truncation (docs/design.md §4.3; LIGGGHTS
``model hertz`` + ``tangential_history``). SI units throughout.

With δ the overlap (m), R* and m* the effective radius and mass, Y*, G* from
:class:`solver.dem.materials.Material` and β = ln e/√(ln²e + π²):

    S_n = 2 Y* √(R*δ),  S_t = 8 G* √(R*δ),  k_n = 4/3 Y* √(R*δ),  k_t = S_t,
    γ_n = −2 √(5/6) β √(S_n m*),  γ_t = −2 √(5/6) β √(S_t m*),
    F_n = k_n δ − γ_n v_n                       (along n, n from the partner to the particle),
    ξ ← ξ + v_t δt, projected onto the tangent plane,  F_t = −k_t ξ − γ_t v_t,
    |F_t| > μ |F_n|  ⇒  F_t ← μ|F_n| F_t/|F_t|,  ξ ← −F_t / k_t  (the spring alone carries it).

v_n = v_rel·n (negative when approaching), v_t the tangential part of the contact-point relative
velocity. Walls and ridges use the same law with R* = R, m* = m.
"""
from __future__ import annotations

import math

import numpy as np

from .kernel_args import kernel

SQRT56 = math.sqrt(5.0 / 6.0)


@kernel
def hertz_history(delta, n, vrel, xi, r_eff, m_eff, y_eff, g_eff, beta, mu, dt, out_f, out_ft):
    """Contact force on the particle for overlap ``delta`` > 0 (m).

    n (3,) unit normal from the partner to the particle; vrel (3,) contact-point velocity of the
    particle relative to the partner (m/s); xi (3,) tangential spring (m), updated in place;
    dt the step (s; 0 = evaluate without advancing the spring). Writes the total force (N) to
    ``out_f`` and the tangential part to ``out_ft``. Returns the scalar normal force F_n (N).
    """
    sq = math.sqrt(r_eff * delta)
    s_n = 2.0 * y_eff * sq
    s_t = 8.0 * g_eff * sq
    k_n = 4.0 / 3.0 * y_eff * sq
    k_t = s_t
    gam_n = -2.0 * SQRT56 * beta * math.sqrt(s_n * m_eff)
    gam_t = -2.0 * SQRT56 * beta * math.sqrt(s_t * m_eff)
    vn = vrel[0] * n[0] + vrel[1] * n[1] + vrel[2] * n[2]
    vt0 = vrel[0] - vn * n[0]
    vt1 = vrel[1] - vn * n[1]
    vt2 = vrel[2] - vn * n[2]
    fn = k_n * delta - gam_n * vn
    # spring: advance, then project onto the current tangent plane
    xi[0] += vt0 * dt
    xi[1] += vt1 * dt
    xi[2] += vt2 * dt
    xn = xi[0] * n[0] + xi[1] * n[1] + xi[2] * n[2]
    xi[0] -= xn * n[0]
    xi[1] -= xn * n[1]
    xi[2] -= xn * n[2]
    ft0 = -k_t * xi[0] - gam_t * vt0
    ft1 = -k_t * xi[1] - gam_t * vt1
    ft2 = -k_t * xi[2] - gam_t * vt2
    ftm = math.sqrt(ft0 * ft0 + ft1 * ft1 + ft2 * ft2)
    fmax = mu * abs(fn)
    if ftm > fmax:
        if ftm > 0.0:
            r = fmax / ftm
            ft0 *= r
            ft1 *= r
            ft2 *= r
        xi[0] = -ft0 / k_t
        xi[1] = -ft1 / k_t
        xi[2] = -ft2 / k_t
    out_ft[0] = ft0
    out_ft[1] = ft1
    out_ft[2] = ft2
    out_f[0] = fn * n[0] + ft0
    out_f[1] = fn * n[1] + ft1
    out_f[2] = fn * n[2] + ft2
    return fn
