"""D3Q19 lattice: velocities c_i, weights w_i, opposite directions, lattice sound speed.

Ordering: 0 is the rest population; directions come in opposite pairs (1,2), (3,4), ... (17,18),
so ``OPP[i] = i + 1`` for odd i and ``i - 1`` for even i > 0. Axis order (x, y, z) is (wall-normal,
spanwise, streamwise); z is the innermost (contiguous) array axis everywhere in ``solver.lbm``.

Source: Qian, d'Humières & Lallemand (1992), Europhys. Lett. 17, 479; Krüger et al. (2017)
*The Lattice Boltzmann Method*, table 3.3. All quantities in lattice units (δx = δt = 1).
"""
import numpy as np

Q = 19
#: lattice velocities c_i (Q, 3), integer, lattice units
C = np.array([
    (0, 0, 0),
    (1, 0, 0), (-1, 0, 0),
    (0, 1, 0), (0, -1, 0),
    (0, 0, 1), (0, 0, -1),
    (1, 1, 0), (-1, -1, 0),
    (1, -1, 0), (-1, 1, 0),
    (1, 0, 1), (-1, 0, -1),
    (1, 0, -1), (-1, 0, 1),
    (0, 1, 1), (0, -1, -1),
    (0, 1, -1), (0, -1, 1),
], dtype=np.int64)
#: weights w_i (Q,), dimensionless: 1/3 rest, 1/18 axis, 1/36 diagonal
W = np.array([1 / 3] + [1 / 18] * 6 + [1 / 36] * 12, dtype=np.float64)
#: index of the opposite direction, c[OPP[i]] = -c[i]
OPP = np.array([0] + [i + 1 if i % 2 == 1 else i - 1 for i in range(1, Q)], dtype=np.int64)
#: squared lattice sound speed c_s^2 = 1/3 (lattice units)
CS2 = 1.0 / 3.0

assert np.all(C[OPP] == -C)
assert abs(W.sum() - 1.0) < 1e-15


def viscosity_from_tau(tau: float) -> float:
    """Kinematic viscosity ν* = c_s²(τ − ½) = (τ − ½)/3, lattice units (δx²/δt)."""
    return (tau - 0.5) / 3.0


def tau_from_viscosity(nu: float) -> float:
    """Relaxation time τ = 3ν* + ½ for kinematic viscosity ν* in lattice units."""
    return 3.0 * nu + 0.5


#: the TRT magic parameter Λ of every TRT operator here unless a caller states another
TRT_MAGIC = 3.0 / 16.0


def trt_tau_minus(tau_plus: float, magic: float = TRT_MAGIC) -> float:
    """TRT odd relaxation time from the magic parameter Λ = (τ⁺ − ½)(τ⁻ − ½).

    Ginzburg, Verhaeghe & d'Humières (2008), Commun. Comput. Phys. 3, 427; Λ = 3/16 puts the
    halfway bounce-back wall exactly half-way for Poiseuille flow. Dimensionless (time steps).
    """
    return 0.5 + magic / (tau_plus - 0.5)


def magic_parameter(collision: str, tau: float, magic: float = TRT_MAGIC) -> float:
    """Λ = (τ⁺ − ½)(τ⁻ − ½) of the operator: ``magic`` for TRT, (τ − ½)² for BGK (one rate, so
    τ⁻ = τ⁺). Dimensionless. It sets the steady bounce-back wall's slip, e.g.
    :func:`solver.verification.lbm.poiseuille_flux_error`."""
    if collision == "bgk":
        return (tau - 0.5) ** 2
    if collision == "trt":
        return float(magic)
    raise ValueError(f"collision: {collision!r}; allowed: bgk, trt")
