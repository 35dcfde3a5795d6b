"""Hertz + tangential history + Coulomb (docs/design.md §4.3) against Hertz theory and the Coulomb law;
DLVO equilibrium of figure 4. Stand-alone DEM (vacuum unless said)."""
import math

import numpy as np
import pytest

from solver.dem import DEM, DEMParams, Geometry, Material, make_state
from solver.errors import ParameterError
from solver.verification import dem as V


def test_effective_moduli_liggghts_definitions():
    """Y* = Y/(2(1−ν²)), 1/G* = 2·2(2−ν)(1+ν)/Y (= Σ(2−ν)/G with G = Y/(2(1+ν)))."""
    m = Material()
    assert m.y_eff == pytest.approx(5e6 / 1.5, rel=1e-14)
    assert m.g_eff == pytest.approx(5e6 / 9, rel=1e-14)
    g = 5e6 / (2 * 1.5)
    assert 1 / m.g_eff == pytest.approx(2 * (2 - 0.5) / g, rel=1e-14)


@pytest.mark.parametrize("kind", ["wall", "pair"])
@pytest.mark.parametrize("v", [1e-4, 1e-3, 1e-2, 1e-1])
def test_restitution_speed_independent(kind, v):
    """e = 0.8 within 1 % at impact speeds over three decades (pair and wall)."""
    e, _ = V.head_on(kind, v, 0.8)
    assert e == pytest.approx(0.8, rel=0.01)


@pytest.mark.parametrize("kind", ["wall", "pair"])
def test_hertz_contact_time(kind):
    """e = 0.999: contact time = 2.868 (m*²/(R*Y*²v))^{1/5} within 1 %; e = 0.8 is longer by
    2–4 % (the issue: 'about 3 %'; measured 2.48 %)."""
    for v in (1e-3, 1e-1):
        _, r = V.head_on(kind, v, 0.999)
        assert r == pytest.approx(1.0, rel=0.01)
        _, r8 = V.head_on(kind, v, 0.8)
        assert 1.02 < r8 < 1.04


def test_coulomb_cases():
    """Stick below μF_n, slide at |F_t| = μ|F_n| above it, rolling friction-free regime 2P/7,
    oblique impacts: sliding regime Δv_t = μ(1+e)v_n (1 %), rolling regime below it."""
    recs = {r.name: r for r in V.coulomb()}
    assert all(r.passed for r in recs.values()), {k: (r.value, r.reference) for k, r in recs.items()}
    assert recs["coulomb_slide"].value == pytest.approx(1.0, rel=1e-3)
    assert recs["coulomb_rolling"].value == pytest.approx(1.0, rel=0.01)
    assert recs["oblique_sliding"].value == pytest.approx(1.0, rel=0.01)


def test_coulomb_never_exceeded_during_sliding_impact():
    """|F_t| ≤ μ|F_n| at every step of an oblique impact (relative 1e-12)."""
    mat = Material(friction=0.3)
    r = 2.5e-6
    st = make_state([[r + 1e-12, 2e-5, 2e-5]], r, mat.density, velocity=[[-1e-2, 0.0, 2e-2]])
    dem = DEM(st, DEMParams(material=mat), Geometry(1e-4, 1e-4, 1e-3))
    seen = 0
    for _ in range(3000):
        dem.step(None, 2e-9, 1)
        if st.position[0, 0] < r:
            seen += 1
            fn = st.force[0, 0]
            ft = math.hypot(st.force[0, 1], st.force[0, 2])
            assert ft <= 0.3 * abs(fn) * (1 + 1e-12)
    assert seen > 100


def test_torque_from_tangential_force_only():
    """Free sphere pushed at its centre by P with 2P/7 < μF_n rolls without slip: the contact
    point is at rest (|v + ω×(−R n)| < 1e-4 |v|) while the centre accelerates at 5P/(7m) (1 %),
    which needs the torque (−R n) × F_t of the tangential contact force and nothing else."""
    mu, ratio = 0.5, 2.0
    ft, fn, vz, slip, om, dz = V.pressed_sphere(ratio, mu, at_contact=False)
    r = 2.5e-6
    m = 3500 * math.pi * (2 * r) ** 3 / 6
    p = ratio * mu * 1e-7
    assert abs(slip) < 1e-4 * abs(vz)
    assert vz == pytest.approx(5 * p / (7 * m) * 20e-6, rel=0.01)


def test_figure4_equilibrium():
    """Figure 4: ζ settles at 0.66σ ± 0.01σ (paper) — also equals the analytic balance ±0.002σ."""
    rec = V.figure4_equilibrium()
    assert rec.value == pytest.approx(0.66, abs=0.01)
    assert rec.value == pytest.approx(rec.details["analytic_equilibrium_sigma"], abs=0.002)


@pytest.mark.parametrize("kw,field", [({"poisson": 0.6}, "poisson"), ({"poisson": -1.0}, "poisson"),
                                      ({"restitution": 0.0}, "restitution"),
                                      ({"restitution": 1.2}, "restitution"),
                                      ({"friction": -0.1}, "mu"), ({"youngs_modulus": 0.0}, "youngs_modulus")])
def test_bad_material(kw, field):
    with pytest.raises(ParameterError) as e:
        Material(**kw)
    assert e.value.field == field


def test_bad_particles_and_hamaker():
    with pytest.raises(ParameterError) as e:
        make_state([[0, 0, 0]], 0.0, 3500)
    assert e.value.field == "diameter"
    with pytest.raises(ParameterError) as e:
        DEMParams(hamaker_wall=-1e-21)
    assert e.value.field == "hamaker_wall"


def test_more_contacts_than_history_slots_is_an_error_not_a_lost_spring():
    """The history kernels run without Numba's runtime; their error still reaches the caller."""
    from solver.dem import MAX_CONTACTS
    r = 2.5e-6
    rng = np.random.default_rng(0)
    centre = np.array([[2e-5, 2e-5, 2e-5]])
    pos = np.vstack([centre, centre + rng.uniform(-0.8, 0.8, (MAX_CONTACTS + 6, 3)) * r])
    dem = DEM(make_state(pos, r, Material().density), DEMParams(), Geometry(1e-4, 1e-4, 1e-3))
    with pytest.raises(ValueError, match="history slots"):
        dem.step(None, 1e-9, 1)
