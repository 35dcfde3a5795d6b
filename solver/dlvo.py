"""DLVO electrostatic forces of §2.1 (Di Vaira et al. 2023) with the Born repulsion of docs/design.md §4.4.

All quantities are SI: separations ζ in m, diameters in m, Hamaker constants in J, forces in N.
Sign convention: positive = repulsive (pushes the surfaces apart), negative = attractive.

Total force F_e = F_LvdW + F_EDL + F_BR, for a sphere of diameter ``d`` and

* ``kind="wall"``: a flat plate — (2.2), (2.5), Born sphere–plate;
* ``kind="pair"``: an identical sphere — (2.3), (2.4), Born sphere–sphere (Feke et al. 1984).

Inner treatment (§2.1): for 0 < ζ < inner_ramp·σ (inner_ramp = 0.6) the force is the linear ramp
from F_e(inner_ramp·σ) to 0 at ζ = 0; zero for ζ ≤ 0. Outer cutoff (§2.2): zero for ζ ≥ 100 nm.

Each equation is one Numba-jitted scalar function (usable inside the DEM loop); the public
:func:`force`, :func:`max_adhesion_force` and :func:`hamaker_for_adhesion` are vectorised /
root-solving wrappers around them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, asdict

import numpy as np
from numba import njit

from solver.errors import ParameterError

# Table 1 defaults (SI).
KAPPA = 0.231e9  # inverse Debye length, 1/m
PERMITTIVITY = 0.708e-9  # absolute fluid permittivity, F/m
PSI = 0.025  # surface potential, V
SIGMA = 0.5e-9  # Stern layer thickness, m
CUTOFF = 100e-9  # outer cutoff ζ_c, m (§2.2)
INNER_RAMP = 0.6  # inner ramp start, in units of σ (§2.1)


@dataclass(frozen=True)
class DLVOConstants:
    """The fixed DLVO constants of table 1 plus the cut-offs of §2.1–2.2 (SI units).

    kappa [1/m], permittivity [F/m], psi [V], sigma [m], cutoff [m], inner_ramp [dimensionless, in σ].
    """

    kappa: float = KAPPA
    permittivity: float = PERMITTIVITY
    psi: float = PSI
    sigma: float = SIGMA
    cutoff: float = CUTOFF
    inner_ramp: float = INNER_RAMP

    def __post_init__(self):
        for name in ("kappa", "permittivity", "sigma", "cutoff"):
            v = getattr(self, name)
            if not (v > 0 and math.isfinite(v)):
                raise ParameterError(name, f"must be a positive finite number, got {v!r}")
        if not (0.0 <= self.psi < math.inf):
            raise ParameterError("psi", f"must be >= 0 V, got {self.psi!r}")
        if not (0.0 < self.inner_ramp and self.inner_ramp * self.sigma < self.cutoff):
            raise ParameterError("inner_ramp", "must satisfy 0 < inner_ramp*sigma < cutoff, got "
                                               f"{self.inner_ramp!r}")

    def as_tuple(self):
        """(kappa, permittivity, psi, sigma, cutoff, inner_ramp) — the scalar arguments of the jitted kernels."""
        return (self.kappa, self.permittivity, self.psi, self.sigma, self.cutoff, self.inner_ramp)


# ----------------------------------------------------------------------------------------------
# One function per equation (scalar, jitted).
# ----------------------------------------------------------------------------------------------
@njit(cache=True)
def lvdw_wall(zeta, hamaker, d):
    """(2.2) London–van der Waals sphere–plate force, N: −A132 d³ / (12 (ζ + d)² ζ²).

    zeta [m] > 0, hamaker A132 [J], d [m].
    """
    return -hamaker / 12.0 * d ** 3 / ((zeta + d) ** 2 * zeta ** 2)


@njit(cache=True)
def lvdw_pair(zeta, hamaker, d):
    """(2.3) London–van der Waals sphere–sphere force, N: −A131 d⁶ / (6 ((d+ζ)² − d²)² (d+ζ)³).

    zeta [m] > 0, hamaker A131 [J], d [m] (identical spheres).
    """
    s = d + zeta
    q = s * s - d * d
    return -hamaker / 6.0 * d ** 6 / (q * q * s ** 3)


@njit(cache=True)
def edl_pair(zeta, d, kappa, permittivity, psi):
    """(2.4) Electric double-layer force between identical spheres, N: π d ε κ ψ² exp(−κζ).

    zeta [m], d [m], kappa [1/m], permittivity [F/m], psi [V].
    """
    return math.pi * d * permittivity * kappa * psi * psi * math.exp(-kappa * zeta)


@njit(cache=True)
def edl_wall(zeta, d, kappa, permittivity, psi):
    """(2.5) Electric double-layer sphere–plate force, N: 2π d ε κ ψ² exp(−κζ).

    zeta [m], d [m], kappa [1/m], permittivity [F/m], psi [V].
    """
    return 2.0 * math.pi * d * permittivity * kappa * psi * psi * math.exp(-kappa * zeta)


@njit(cache=True)
def born_wall(zeta, hamaker, d, sigma):
    """Born repulsion sphere–plate (docs/design.md §4.4, pairwise integration), N: F = −dV/dζ of
    V = A σ⁶/7560 [(8a+ζ)/(2a+ζ)⁷ + (6a−ζ)/ζ⁷], a = d/2 (analytic derivative).

    zeta [m] > 0, hamaker [J], d [m], sigma [m].
    """
    a = 0.5 * d
    s = 2.0 * a + zeta
    dv = (1.0 / s ** 7 - 7.0 * (8.0 * a + zeta) / s ** 8
          - 1.0 / zeta ** 7 - 7.0 * (6.0 * a - zeta) / zeta ** 8)
    return -hamaker * sigma ** 6 / 7560.0 * dv


@njit(cache=True)
def born_pair(zeta, hamaker, d, sigma):
    """Born repulsion sphere–sphere (Feke et al. 1984; docs/design.md §4.4), N: F = −dV/dζ of
    V = Aσ⁶/(37800 r) [(r²−14ar+54a²)/(r−2a)⁷ − 2(r²−60a²)/r⁷ + (r²+14ar+54a²)/(r+2a)⁷],
    a = d/2, r = 2a + ζ (analytic derivative; dr/dζ = 1).

    zeta [m] > 0, hamaker [J], d [m], sigma [m].
    """
    a = 0.5 * d
    r = 2.0 * a + zeta
    um = zeta  # r − 2a
    up = r + 2.0 * a
    n1 = r * r - 14.0 * a * r + 54.0 * a * a
    n2 = r * r - 60.0 * a * a
    n3 = r * r + 14.0 * a * r + 54.0 * a * a
    s = n1 / um ** 7 - 2.0 * n2 / r ** 7 + n3 / up ** 7
    ds = ((2.0 * r - 14.0 * a) / um ** 7 - 7.0 * n1 / um ** 8
          - 2.0 * (2.0 * r / r ** 7 - 7.0 * n2 / r ** 8)
          + (2.0 * r + 14.0 * a) / up ** 7 - 7.0 * n3 / up ** 8)
    dv = hamaker * sigma ** 6 / 37800.0 * (ds / r - s / (r * r))
    return -dv


@njit(cache=True)
def raw_wall(zeta, hamaker, d, kappa, permittivity, psi, sigma):
    """(2.1) total sphere–plate force without cut-offs, N: (2.2) + (2.5) + Born."""
    return (lvdw_wall(zeta, hamaker, d) + edl_wall(zeta, d, kappa, permittivity, psi)
            + born_wall(zeta, hamaker, d, sigma))


@njit(cache=True)
def raw_pair(zeta, hamaker, d, kappa, permittivity, psi, sigma):
    """(2.1) total sphere–sphere force without cut-offs, N: (2.3) + (2.4) + Born."""
    return (lvdw_pair(zeta, hamaker, d) + edl_pair(zeta, d, kappa, permittivity, psi)
            + born_pair(zeta, hamaker, d, sigma))


@njit(cache=True)
def force_wall_scalar(zeta, hamaker, d, kappa, permittivity, psi, sigma, cutoff, ramp):
    """Sphere–plate F_e with the inner ramp (§2.1) and outer cutoff (§2.2), N. ζ in m."""
    if zeta <= 0.0 or zeta >= cutoff:
        return 0.0
    z0 = ramp * sigma
    if zeta < z0:
        return raw_wall(z0, hamaker, d, kappa, permittivity, psi, sigma) * (zeta / z0)
    return raw_wall(zeta, hamaker, d, kappa, permittivity, psi, sigma)


@njit(cache=True)
def force_pair_scalar(zeta, hamaker, d, kappa, permittivity, psi, sigma, cutoff, ramp):
    """Sphere–sphere F_e with the inner ramp (§2.1) and outer cutoff (§2.2), N. ζ in m."""
    if zeta <= 0.0 or zeta >= cutoff:
        return 0.0
    z0 = ramp * sigma
    if zeta < z0:
        return raw_pair(z0, hamaker, d, kappa, permittivity, psi, sigma) * (zeta / z0)
    return raw_pair(zeta, hamaker, d, kappa, permittivity, psi, sigma)


@njit(cache=True)
def _force_array(kind_pair, zeta, hamaker, d, kappa, permittivity, psi, sigma, cutoff, ramp):
    out = np.empty(zeta.size)
    for k in range(zeta.size):
        if kind_pair:
            out[k] = force_pair_scalar(zeta[k], hamaker, d, kappa, permittivity, psi, sigma, cutoff, ramp)
        else:
            out[k] = force_wall_scalar(zeta[k], hamaker, d, kappa, permittivity, psi, sigma, cutoff, ramp)
    return out


# ----------------------------------------------------------------------------------------------
# Public API
# ----------------------------------------------------------------------------------------------
def _check(kind, hamaker, diameter, field_hamaker="hamaker"):
    if kind not in ("wall", "pair"):
        raise ParameterError("kind", f"must be 'wall' or 'pair', got {kind!r}")
    if not (np.isfinite(diameter) and diameter > 0):
        raise ParameterError("diameter", f"must be > 0 m, got {diameter!r}")
    if not (np.isfinite(hamaker) and hamaker >= 0):
        raise ParameterError(field_hamaker, f"must be >= 0 J, got {hamaker!r}")


def constants_of(**constants) -> DLVOConstants:
    """A :class:`DLVOConstants` from keyword overrides of the table-1 defaults."""
    if "constants" in constants and isinstance(constants["constants"], DLVOConstants):
        c = constants.pop("constants")
        return DLVOConstants(**{**asdict(c), **constants})
    return DLVOConstants(**constants)


def force(kind, separation, hamaker, diameter, **constants):
    """Total DLVO force F_e (§2.1 with the inner ramp and 100 nm cutoff), newtons.

    kind: "wall" (sphere–plate, A132) or "pair" (identical spheres, A131); separation ζ in m
    (scalar or array; vectorised); hamaker in J (≥ 0); diameter in m (> 0); ``constants`` override
    the table-1 defaults of :class:`DLVOConstants` (kappa, permittivity, psi, sigma, cutoff, inner_ramp).
    Negative = attraction. Returns a float for scalar input, else an array of separation's shape.
    """
    _check(kind, hamaker, diameter)
    c = constants_of(**constants)
    z = np.asarray(separation, dtype=np.float64)
    out = _force_array(kind == "pair", z.ravel(), float(hamaker), float(diameter), *c.as_tuple())
    if z.ndim == 0:
        return float(out[0])
    return out.reshape(z.shape)


def _minimum(kind, hamaker, diameter, c: DLVOConstants):
    """(ζ_min, F_min) of the force over (0, cutoff): dense log grid, then bounded Brent refine."""
    from scipy.optimize import minimize_scalar

    z = np.geomspace(c.inner_ramp * c.sigma, c.cutoff * (1 - 1e-12), 4001)
    f = _force_array(kind == "pair", z, float(hamaker), float(diameter), *c.as_tuple())
    i = int(np.argmin(f))
    lo, hi = z[max(i - 1, 0)], z[min(i + 1, z.size - 1)]
    if i == 0:  # minimum at the ramp start (the ramp is linear in ζ, so nothing lower inside it)
        return z[0], f[0]
    fun = lambda x: _force_array(kind == "pair", np.array([x]), float(hamaker), float(diameter), *c.as_tuple())[0]
    res = minimize_scalar(fun, bounds=(lo, hi), method="bounded", options={"xatol": 1e-16})
    return (res.x, res.fun) if res.fun < f[i] else (z[i], f[i])


def max_adhesion_force(kind, hamaker, diameter, **constants):
    """Maximum adhesion force F_a = −min_ζ F_e (table 1), newtons, positive magnitude (0 if F_e ≥ 0
    everywhere). kind "wall" (A132) or "pair" (A131); hamaker in J; diameter in m."""
    _check(kind, hamaker, diameter)
    c = constants_of(**constants)
    if hamaker == 0:
        f = force(kind, np.geomspace(c.inner_ramp * c.sigma, c.cutoff, 2001), 0.0, diameter, **asdict(c))
        return float(max(0.0, -f.min()))
    return float(max(0.0, -_minimum(kind, hamaker, diameter, c)[1]))


def zeta_of_max_adhesion(kind, hamaker, diameter, **constants):
    """Separation ζ (m) where the attractive force is largest (≈ 0.72σ for table 1)."""
    _check(kind, hamaker, diameter)
    return float(_minimum(kind, hamaker, diameter, constants_of(**constants))[0])


HAMAKER_RANGE = (0.0, 1.0e-18)  # J: physical Hamaker constants lie well inside (≈1e-21–1e-19)


def hamaker_for_adhesion(kind, Ad, v_mean_si, diameter, rho_f, nu, **constants):
    """Hamaker constant (J) whose maximum adhesion force gives adhesion number ``Ad``:
    F_a = Ad · 3π ρ_f ν d ⟨v⟩ ((2.6) for kind "wall" → A132, (2.7) for "pair" → A131).

    v_mean_si ⟨v⟩ in m/s, diameter d in m, rho_f in kg/m³, nu in m²/s. F_a(A) is monotone in A, so
    a bracketing root solve over :data:`HAMAKER_RANGE` is used. Returns 0 for Ad = 0; raises
    ParameterError naming ``Ad_w`` / ``Ad_p`` when no Hamaker constant in that range reaches it.
    """
    from scipy.optimize import brentq

    field = "Ad_w" if kind == "wall" else "Ad_p"
    _check(kind, 0.0, diameter)
    for name, v in (("v_mean", v_mean_si), ("rho_f", rho_f), ("nu", nu)):
        if not (np.isfinite(v) and v > 0):
            raise ParameterError(name, f"must be > 0, got {v!r}")
    if not (np.isfinite(Ad) and Ad >= 0):
        raise ParameterError(field, f"must be >= 0, got {Ad!r}")
    if Ad == 0:
        return 0.0
    target = Ad * 3.0 * math.pi * rho_f * nu * diameter * v_mean_si
    c = constants_of(**constants)
    g = lambda a: max_adhesion_force(kind, a, diameter, **asdict(c)) - target
    a_hi = HAMAKER_RANGE[1]
    if g(a_hi) < 0:
        raise ParameterError(
            field, f"{Ad} needs an adhesion force {target:.3e} N above what a Hamaker constant "
                   f"<= {a_hi:.0e} J gives ({g(a_hi) + target:.3e} N) at d = {diameter} m; "
                   f"allowed range is 0 <= {field} <= {(g(a_hi) + target) / (target / Ad):.4g}")
    a_lo = 0.0
    if g(a_lo) >= 0:  # electrostatic double layer alone cannot give adhesion, so F_a(0) = 0 < target
        return 0.0
    return float(brentq(g, a_lo, a_hi, xtol=1e-30, rtol=1e-12))
