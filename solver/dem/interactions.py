"""Per-interaction force kernels of one DEM evaluation (SI), each adding one interaction's force
and torque to ``b.force`` / ``b.torque`` (``b`` a :class:`~solver.dem.kernel_args.Particles`):

* :func:`hertz_pair` — Hertz + tangential history + Coulomb between two particles;
* :func:`hertz_wall` — the same law against a plane or ridge box (R* = R, m* = m);
* :func:`dlvo_pair` — DLVO sphere–sphere along the centre line (:func:`solver.dlvo.force_pair_scalar`);
* :func:`dlvo_wall` — DLVO sphere–plate of a recessed plane, along its normal ±x.

:func:`solver.dem.forces.compute_forces` detects the interactions and composes these.
"""
from __future__ import annotations


from solver.dlvo import force_pair_scalar, force_wall_scalar
from .contact import hertz_history
from .history import lookup, store
from .kernel_args import kernel


@kernel
def hertz_pair(b, i, j, delta, nv, law, dt, new, w):
    """Contact of particles i < j with overlap ``delta`` > 0 (m) and normal ``nv`` from j to i;
    the spring lives in row i under partner j. ``law`` a ContactLaw, ``dt`` the spring step (s),
    ``new`` the History being written, ``w`` the Work scratch."""
    ri = b.radius[i]
    rj = b.radius[j]
    r_eff = ri * rj / (ri + rj)
    m_eff = b.mass[i] * b.mass[j] / (b.mass[i] + b.mass[j])
    omega = b.omega
    vel = b.velocity
    vrel = w.vrel
    # contact-point relative velocity: v_i − v_j − (R_i ω_i + R_j ω_j) × n
    w0 = ri * omega[i, 0] + rj * omega[j, 0]
    w1 = ri * omega[i, 1] + rj * omega[j, 1]
    w2 = ri * omega[i, 2] + rj * omega[j, 2]
    vrel[0] = vel[i, 0] - vel[j, 0] - (w1 * nv[2] - w2 * nv[1])
    vrel[1] = vel[i, 1] - vel[j, 1] - (w2 * nv[0] - w0 * nv[2])
    vrel[2] = vel[i, 2] - vel[j, 2] - (w0 * nv[1] - w1 * nv[0])
    lookup(b.hist_partner, b.hist_xi, i, j, w.xi)
    hertz_history(delta, nv, vrel, w.xi, r_eff, m_eff, law.y_eff, law.g_eff, law.beta, law.mu,
                  dt, w.f, w.ft)
    store(new, i, j, w.xi)
    f = w.f
    ft = w.ft
    c0 = nv[1] * ft[2] - nv[2] * ft[1]
    c1 = nv[2] * ft[0] - nv[0] * ft[2]
    c2 = nv[0] * ft[1] - nv[1] * ft[0]
    force = b.force
    torque = b.torque
    for k in range(3):
        force[i, k] += f[k]
        force[j, k] -= f[k]
    # torques: i: (−R_i n) × F_t ; j: (R_j n) × (−F_t) = −R_j n × F_t
    torque[i, 0] -= ri * c0
    torque[i, 1] -= ri * c1
    torque[i, 2] -= ri * c2
    torque[j, 0] -= rj * c0
    torque[j, 1] -= rj * c1
    torque[j, 2] -= rj * c2


@kernel
def hertz_wall(b, i, code, delta, n, law, dt, new, w):
    """Contact of particle i with wall object ``code`` (a negative history partner code, see
    :mod:`solver.dem.state`), overlap ``delta`` > 0 (m), unit normal ``n`` from the wall to the
    particle; other arguments as :func:`hertz_pair`."""
    r = b.radius[i]
    omega = b.omega
    vel = b.velocity
    vrel = w.vrel
    # contact-point velocity: v − R ω × n (the contact point is at −R n from the centre)
    vrel[0] = vel[i, 0] - r * (omega[i, 1] * n[2] - omega[i, 2] * n[1])
    vrel[1] = vel[i, 1] - r * (omega[i, 2] * n[0] - omega[i, 0] * n[2])
    vrel[2] = vel[i, 2] - r * (omega[i, 0] * n[1] - omega[i, 1] * n[0])
    lookup(b.hist_partner, b.hist_xi, i, code, w.xi)
    hertz_history(delta, n, vrel, w.xi, r, b.mass[i], law.y_eff, law.g_eff, law.beta, law.mu,
                  dt, w.f, w.ft)
    store(new, i, code, w.xi)
    f = w.f
    ft = w.ft
    force = b.force
    torque = b.torque
    for k in range(3):
        force[i, k] += f[k]
    # torque = (−R n) × F_t
    torque[i, 0] += -r * (n[1] * ft[2] - n[2] * ft[1])
    torque[i, 1] += -r * (n[2] * ft[0] - n[0] * ft[2])
    torque[i, 2] += -r * (n[0] * ft[1] - n[1] * ft[0])


@kernel
def dlvo_pair(b, i, j, zeta, nv, el):
    """DLVO force between particles i and j at surface gap ``zeta`` (m), along ``nv`` (from j to
    i; positive = repulsive); the equivalent diameter 4 R_i R_j/(R_i + R_j) is d for identical
    spheres. ``el`` a DLVOLaw."""
    ri = b.radius[i]
    rj = b.radius[j]
    d_eq = 4.0 * ri * rj / (ri + rj)  # = d for identical spheres
    fe = force_pair_scalar(zeta, el.a_pair, d_eq, el.kappa, el.permittivity, el.psi, el.sigma,
                           el.cutoff, el.ramp)
    force = b.force
    for k in range(3):
        force[i, k] += fe * nv[k]
        force[j, k] -= fe * nv[k]


@kernel
def dlvo_wall(b, i, gap, upper, el):
    """DLVO sphere–plate force on particle i at ``gap`` (m) from a recessed plane, along its
    normal: +x from the lower plane, −x from the upper (``upper`` True). ``el`` a DLVOLaw."""
    fe = force_wall_scalar(gap, el.a_wall, 2.0 * b.radius[i], el.kappa, el.permittivity, el.psi,
                           el.sigma, el.cutoff, el.ramp)
    if upper:
        b.force[i, 0] -= fe
    else:
        b.force[i, 0] += fe
