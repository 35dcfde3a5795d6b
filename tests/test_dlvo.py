"""DLVO forces of §2.1 / docs/design.md §4.4 against table 1 and their own analytic definitions."""
import math

import numpy as np
import pytest

from solver import dlvo
from solver.errors import ParameterError
from solver.verification.dem import table1_adhesion

D = 5e-6
S = dlvo.SIGMA


@pytest.mark.parametrize("kind,a,ref", [("wall", 2e-21, 1.94e-9), ("wall", 18.7e-21, 42.78e-9),
                                        ("pair", 2e-21, 0.97e-9), ("pair", 10e-21, 10.75e-9)])
def test_table1_max_adhesion_within_half_percent(kind, a, ref):
    """Table 1 maximum adhesion forces (d = 5 µm), relative tolerance 0.5 %."""
    assert dlvo.max_adhesion_force(kind, a, D) == pytest.approx(ref, rel=5e-3)


def test_table1_records_pass_and_linear_in_d():
    recs = table1_adhesion()
    assert all(r.passed for r in recs), [(r.name, r.value) for r in recs if not r.passed]
    # F_e ∝ d (Derjaguin): doubling d doubles F_a within 0.5 %
    assert recs[-1].value == pytest.approx(2.0, rel=5e-3)


def test_max_adhesion_near_072_sigma():
    """§2.3: the electrostatic minimum occurs at ζ ≈ 0.72σ (to 0.01σ)."""
    for kind, a in (("wall", 2e-21), ("wall", 8.4e-21), ("pair", 10e-21)):
        assert dlvo.zeta_of_max_adhesion(kind, a, D) / S == pytest.approx(0.72, abs=0.01)


def _potential_wall(z, a_h, d):
    a = d / 2
    return (-a_h / 6 * (a / z + a / (2 * a + z) + math.log(z / (2 * a + z)))  # Hamaker sphere-plate
            ), a_h * S ** 6 / 7560 * ((8 * a + z) / (2 * a + z) ** 7 + (6 * a - z) / z ** 7)


def _born_pair_potential(z, a_h, d):
    a = d / 2
    r = 2 * a + z
    return a_h * S ** 6 / (37800 * r) * ((r * r - 14 * a * r + 54 * a * a) / (r - 2 * a) ** 7
                                        - 2 * (r * r - 60 * a * a) / r ** 7
                                        + (r * r + 14 * a * r + 54 * a * a) / (r + 2 * a) ** 7)


@pytest.mark.parametrize("z", [0.3 * S, 0.6 * S, 0.72 * S, 2 * S, 20 * S])
def test_born_forces_are_minus_derivative_of_potentials(z):
    """Analytic Born derivatives equal −dV/dζ by central differences (relative 1e-6)."""
    a_h = 8.4e-21
    h = z * 1e-5
    vw = lambda x: _potential_wall(x, a_h, D)[1]
    fd = -(vw(z + h) - vw(z - h)) / (2 * h)
    assert dlvo.born_wall(z, a_h, D, S) == pytest.approx(fd, rel=1e-6)
    vp = lambda x: _born_pair_potential(x, a_h, D)
    fd = -(vp(z + h) - vp(z - h)) / (2 * h)
    assert dlvo.born_pair(z, a_h, D, S) == pytest.approx(fd, rel=1e-6)


def test_lvdw_equations_2_2_and_2_3_are_derivatives_of_hamaker_potentials():
    """(2.2) is −dV/dζ of Hamaker's sphere–plate potential (relative 1e-6)."""
    a_h, z = 4.5e-21, 3 * S
    h = z * 1e-5
    vw = lambda x: _potential_wall(x, a_h, D)[0]
    assert dlvo.lvdw_wall(z, a_h, D) == pytest.approx(-(vw(z + h) - vw(z - h)) / (2 * h), rel=1e-6)
    # (2.3) at small ζ → Derjaguin limit −A d / (24 ζ²) (sphere–sphere, R_eff = d/4)
    z = 1e-3 * D
    assert dlvo.lvdw_pair(z, a_h, D) == pytest.approx(-a_h * D / (24 * z * z), rel=3e-3)


def test_edl_equations_2_4_2_5():
    z = 10e-9
    f = math.pi * D * dlvo.PERMITTIVITY * dlvo.KAPPA * dlvo.PSI ** 2 * math.exp(-dlvo.KAPPA * z)
    assert dlvo.edl_pair(z, D, dlvo.KAPPA, dlvo.PERMITTIVITY, dlvo.PSI) == pytest.approx(f, rel=1e-14)
    assert dlvo.edl_wall(z, D, dlvo.KAPPA, dlvo.PERMITTIVITY, dlvo.PSI) == pytest.approx(2 * f, rel=1e-14)


def test_ramp_cutoff_and_vectorisation():
    a_h = 18.7e-21
    z0 = 0.6 * S
    f0 = dlvo.force("wall", z0, a_h, D)
    # linear ramp from F_e(0.6σ) to 0 at ζ = 0; zero for ζ ≤ 0 and ζ ≥ 100 nm
    for frac in (0.1, 0.5, 0.9):
        assert dlvo.force("wall", frac * z0, a_h, D) == pytest.approx(frac * f0, rel=1e-12)
    assert dlvo.force("wall", 0.0, a_h, D) == 0.0
    assert dlvo.force("wall", -1e-9, a_h, D) == 0.0
    assert dlvo.force("pair", 100e-9, a_h, D) == 0.0
    assert dlvo.force("pair", 99e-9, a_h, D) != 0.0
    z = np.linspace(-1e-9, 2e-7, 12).reshape(3, 4)
    out = dlvo.force("pair", z, a_h, D)
    assert out.shape == (3, 4)
    assert out[1, 2] == dlvo.force("pair", float(z[1, 2]), a_h, D)
    # attraction is negative near the minimum; a 100 nm force is ~1e-5 of F_a or less (§2.2)
    assert dlvo.force("wall", 0.72 * S, a_h, D) < 0
    assert abs(dlvo.force("wall", 99.9e-9, a_h, D)) < 1e-4 * dlvo.max_adhesion_force("wall", a_h, D)


def test_jitted_scalars_match_public_api():
    c = dlvo.DLVOConstants()
    for z in (0.1 * S, 0.7 * S, 5 * S):
        assert dlvo.force_wall_scalar(z, 8.4e-21, D, *c.as_tuple()) == dlvo.force("wall", z, 8.4e-21, D)
        assert dlvo.force_pair_scalar(z, 8.4e-21, D, *c.as_tuple()) == dlvo.force("pair", z, 8.4e-21, D)


def test_constants_override():
    # a larger surface potential raises the EDL repulsion and lowers the adhesion
    assert (dlvo.max_adhesion_force("wall", 4.5e-21, D, psi=0.03)
            < dlvo.max_adhesion_force("wall", 4.5e-21, D))


@pytest.mark.parametrize("kind,ad", [("wall", 70.0), ("wall", 4.5), ("pair", 2.0)])
def test_hamaker_for_adhesion_round_trip(kind, ad):
    """Root solve of F_a(A) = Ad·3πρνd⟨v⟩: the result reproduces Ad to 1e-6 relative."""
    v = 9 * 0.1 * 1e-6 / (3.5 * D)  # (2.10) St = 0.1
    a_h = dlvo.hamaker_for_adhesion(kind, ad, v, D, 1000.0, 1e-6)
    fa = dlvo.max_adhesion_force(kind, a_h, D)
    assert fa / (3 * math.pi * 1000.0 * 1e-6 * D * v) == pytest.approx(ad, rel=1e-6)


def test_hamaker_for_adhesion_table1_inverse():
    """Inverse of table 1: the A132 that gives 42.78 nN is 18.7e-21 J (to 0.5 %)."""
    c = 3 * math.pi * 1000.0 * 1e-6 * D
    v = 0.01
    a_h = dlvo.hamaker_for_adhesion("wall", 42.78e-9 / (c * v), v, D, 1000.0, 1e-6)
    assert a_h == pytest.approx(18.7e-21, rel=5e-3)


def test_hamaker_for_adhesion_zero_and_unreachable():
    assert dlvo.hamaker_for_adhesion("pair", 0.0, 0.05, D, 1000.0, 1e-6) == 0.0
    with pytest.raises(ParameterError) as e:
        dlvo.hamaker_for_adhesion("wall", 1e9, 0.05, D, 1000.0, 1e-6)
    assert e.value.field == "Ad_w"
    with pytest.raises(ParameterError) as e:
        dlvo.hamaker_for_adhesion("pair", 1e9, 0.05, D, 1000.0, 1e-6)
    assert e.value.field == "Ad_p"


@pytest.mark.parametrize("kw,field", [({"diameter": 0.0}, "diameter"), ({"diameter": -1e-6}, "diameter"),
                                      ({"hamaker": -1e-21}, "hamaker")])
def test_bad_input(kw, field):
    args = {"kind": "wall", "hamaker": 2e-21, "diameter": D, **kw}
    with pytest.raises(ParameterError) as e:
        dlvo.force(args["kind"], 1e-9, args["hamaker"], args["diameter"])
    assert e.value.field == field
    with pytest.raises(ParameterError):
        dlvo.force("plate", 1e-9, 2e-21, D)
