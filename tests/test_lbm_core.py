"""LBM core: lattice, equilibrium, PSM weighting, geometry, bad input, and the fused AA kernel
against a plain numpy two-lattice reference (same physics, written independently)."""
import numpy as np
import pytest

from solver.errors import ParameterError
from solver.lbm import geometry
from solver.lbm.lattice import C, W, OPP, Q, trt_tau_minus
from solver.lbm.fluid import Fluid, check_mach
from solver.lbm.psm import b_weight, sphere_fields
from solver.lbm.equilibrium import equilibrium


def test_lattice_isotropy():
    assert np.all(C[OPP] == -C)
    assert W.sum() == pytest.approx(1.0, abs=1e-15)
    # second and fourth moment isotropy: Σ w c_a c_b = δ_ab/3
    m2 = np.einsum("i,ia,ib->ab", W, C, C)
    assert np.allclose(m2, np.eye(3) / 3, atol=1e-15)
    assert (1 / (trt_tau_minus(1.0) - 0.5)) and (1.0 - 0.5) * (trt_tau_minus(1.0) - 0.5) == pytest.approx(3 / 16)


def test_equilibrium_moments():
    rho, u = 1.03, np.array([0.02, -0.01, 0.05])
    feq = np.array(equilibrium(rho, *u))
    assert feq.sum() == pytest.approx(rho, rel=1e-14)
    assert np.allclose(feq @ C, rho * u, atol=1e-15)


def test_b_weighting():
    assert b_weight(0.0, 1.0) == 0.0
    assert b_weight(1.0, 1.0) == pytest.approx(1.0)
    assert b_weight(0.5, 1.0) == pytest.approx(0.5 * 0.5 / (0.5 + 0.5))


def test_sphere_fraction_volume():
    R = 4.3
    eps, B, us = sphere_fields((16, 16, 16), [(8.2, 7.9, 8.4)], R, 1.0, velocities=[(0.1, 0, 0)])
    assert eps.sum() == pytest.approx(4 / 3 * np.pi * R ** 3, rel=0.01)
    eps8, _, _ = sphere_fields((16, 16, 16), [(8.2, 7.9, 8.4)], R, 1.0, subsample=8)
    assert eps8.sum() == pytest.approx(4 / 3 * np.pi * R ** 3, rel=0.01)
    assert np.all(us[0][eps > 0] == 0.1)


def test_test_cell_default():
    g = geometry.test_cell()
    assert g.shape == (21, 150, 200)
    assert g.w_lu == 18 and g.a_lu == 1 and g.origin_x == 1
    assert g.w_d_effective == pytest.approx(1.8)
    assert g.upper_plane_x == 19.0
    assert len(g.ridge_boxes) == 10  # 5 ridges x 2 walls
    # every box is solid in the mask: node centre (i+0.5-ox, j+0.5, k+0.5)
    for xlo, xhi, ylo, yhi, zlo, zhi in g.ridge_boxes:
        i = int(np.floor(0.5 * (xlo + xhi))) + g.origin_x
        k = int(np.floor(0.5 * (zlo + zhi)))
        assert g.solid[i, 0, k] == 1
    # fluid between the ridges on the first layer
    assert g.solid[1, 0, 0] == 0 and g.solid[0].all() and g.solid[-1].all()
    # ridges face each other
    assert np.array_equal(g.solid[1], g.solid[-2])


def test_test_cell_rounding_reported():
    g = geometry.test_cell(w_d=1.83, resolution=6, profile="triangular", a_d=0.34)
    assert g.w_lu == 11 and g.w_d_effective == pytest.approx(11 / 6)
    assert g.a_lu == 2


@pytest.mark.parametrize("kw,field", [
    (dict(shape=(10, 10, 10), tau=0.5), "tau"),
    (dict(shape=(10, 10, 10), tau=0.3), "tau"),
    (dict(shape=(2, 10, 10), tau=1.0), "shape"),
    (dict(shape=(10, 10, 10), tau=1.0, u_target=0.2), "u_target"),
])
def test_bad_input_fluid(kw, field):
    with pytest.raises(ParameterError) as e:
        Fluid(**kw)
    assert e.value.field == field


def test_bad_input_geometry():
    with pytest.raises(ParameterError) as e:
        geometry.test_cell(resolution=3)
    assert e.value.field == "resolution"
    with pytest.raises(ParameterError):
        check_mach(0.06)


# ---------------------------------------------------------------- numpy reference
def _ref_step(f, solid, B, us, F, omega_plus, omega_minus, superpose=False):
    """Plain two-lattice collide + pull-stream with halfway bounce-back (numpy, float64)."""
    rho = f.sum(0)
    j = np.einsum("ia,i...->a...", C.astype(float), f)
    u = (j + 0.5 * F[:, None, None, None]) / rho

    def feq_of(v):
        cu = np.einsum("ia,a...->i...", C.astype(float), v)
        u2 = (v ** 2).sum(0)
        return W[:, None, None, None] * rho * (1 + 3 * cu + 4.5 * cu ** 2 - 1.5 * u2)

    feq = feq_of(u)
    fo, eo = f[OPP], feq[OPP]
    om = -omega_plus * 0.5 * ((f + fo) - (feq + eo)) - omega_minus * 0.5 * ((f - fo) - (feq - eo))
    cu = np.einsum("ia,a...->i...", C.astype(float), u)
    cf = (C.astype(float) @ F)[:, None, None, None]
    uf = np.einsum("a,a...->...", F, u)
    S = W[:, None, None, None] * ((1 - omega_plus / 2) * (9 * cu * cf - 3 * uf) + (1 - omega_minus / 2) * 3 * cf)
    feqs = feq_of(us)
    if superpose:
        Os = feqs - f + (1 - omega_plus) * (f - feq)
    else:
        Os = fo - eo + feqs - f
    post = f + (1 - B) * (om + S) + B * Os
    force = -np.einsum("ia,i...->a...", C.astype(float), B * Os)
    new = np.empty_like(f)
    for i in range(Q):
        streamed = np.roll(post[i], shift=tuple(C[i]), axis=(0, 1, 2))
        src_solid = np.roll(solid, shift=tuple(C[i]), axis=(0, 1, 2)).astype(bool)
        new[i] = np.where(src_solid, post[OPP[i]], streamed)
    return new, force


@pytest.mark.parametrize("collision,superpose,dtype,merge_gap", [
    ("trt", False, np.float64, 0), ("bgk", True, np.float64, 0), ("trt", False, np.float32, 0),
    ("bgk", False, np.float64, 8)])
def test_aa_kernel_matches_reference(collision, superpose, dtype, merge_gap):
    rng = np.random.default_rng(3)
    shape = (9, 6, 11)
    solid = np.zeros(shape, np.uint8)
    solid[0] = 1
    solid[-1] = 1
    solid[1, :, 3:6] = 1  # ridge
    F = np.array([1e-5, 0.0, 2e-5])
    tau = 0.9
    fl = Fluid(shape, tau, collision=collision, body_force=F, solid=solid, psm=True,
               superposition=superpose, dtype=dtype)
    eps, B, us = sphere_fields(shape, [(4.0, 3.0, 7.5)], 2.2, tau, origin_x=1.0, periodic_x=False,
                               velocities=[(0.01, -0.005, 0.02)])
    fl.psm_merge_gap = merge_gap
    fl.set_psm(eps=eps, us=us)
    u0 = 0.02 * rng.standard_normal((3,) + shape)
    fl.initialise(1.0 + 0.01 * rng.standard_normal(shape), u0)
    f = np.array([fl.f[i].astype(np.float64) + fl.weight_shift * W[i] for i in range(Q)])
    fluid = solid == 0
    for n in range(5):
        f, force = _ref_step(f, solid, fl.B, fl.us, F, fl.omega_plus, fl.omega_minus, superpose)
        fl.step(1)
        rho_r = f.sum(0)
        u_r = (np.einsum("ia,i...->a...", C.astype(float), f) + 0.5 * F[:, None, None, None]) / rho_r
        rho, u = fl.fields()
        atol = 1e-12 if dtype == np.float64 else 2e-6
        assert np.allclose(rho[fluid], rho_r[fluid], atol=atol, rtol=0)
        assert np.allclose(u[:, fluid], u_r[:, fluid], atol=atol, rtol=0)
        sel = fl.B > 0
        assert np.allclose(fl.force[:, sel], force[:, sel], atol=atol, rtol=0)


def test_psm_flags_set_externally_match_set_psm():
    # the coupling sets B and ORs the PSM line bit itself (no full rescan); results must equal
    # the set_psm path bit for bit
    shape = (10, 6, 12)
    tau = 1.0
    eps, B, us = sphere_fields(shape, [(5.0, 3.0, 6.0)], 2.4, tau, velocities=[(0.0, 0.0, 0.01)])
    a = Fluid(shape, tau, body_force=1e-5, psm=True)
    a.set_psm(eps=eps, us=us)
    b = Fluid(shape, tau, body_force=1e-5, psm=True)
    b.update_flags()
    b.B[...] = a.B
    b.us[...] = us
    lines = np.unique(np.argwhere(a.B > 0)[:, :2] @ np.array([shape[1], 1]))
    b.mark_psm_lines(lines)
    a.step(6)
    b.step(6)
    for i in range(Q):
        assert np.array_equal(a.f[i], b.f[i])
    sel = a.B > 0
    assert np.array_equal(a.force[:, sel], b.force[:, sel])


@pytest.mark.parametrize("superpose", [False, True])
def test_fused_psm_node_equals_operator_composition(superpose):
    """kernels.node_psm (pair-wise fused, shifted storage) = f + (1 − B)(Ω_TRT + S_Guo) + B Ω^s
    composed from the per-equation functions on unshifted float64 values; force −B Σ Ω^s c."""
    from solver.lbm import kernels
    from solver.lbm.collision import moments, collide_trt
    from solver.lbm.forcing import guo_source
    from solver.lbm.psm_node import psm_nebb, psm_superposition, momentum_of
    rng = np.random.default_rng(3)
    omega_plus, omega_minus = 1 / 0.8, 1 / trt_tau_minus(0.8)
    F = np.array([1e-5, -2e-5, 3e-5])
    for _ in range(5):
        f = W * (1.0 + 0.02 * rng.standard_normal(Q)) + 0.01 * W * (C @ rng.standard_normal(3))
        b, us = rng.uniform(0.05, 1.0), 0.02 * rng.standard_normal(3)
        rho, jx, jy, jz = moments(tuple(f))
        u = (np.array([jx, jy, jz]) + 0.5 * F) / rho
        feq = equilibrium(rho, *u)
        o = np.array(collide_trt(tuple(f), feq, omega_plus, omega_minus))
        s = np.array(guo_source(*u, *F, omega_plus, omega_minus))
        feqs = equilibrium(rho, *us)
        q = psm_superposition(tuple(f), feq, feqs, omega_plus) if superpose else psm_nebb(tuple(f), feq, feqs)
        ref = f + (1 - b) * (o + s) + b * np.array(q)
        fref = -b * np.array(momentum_of(q))
        for dt, weight_shift, tol in ((np.float64, 0.0, 1e-15), (np.float32, 1.0, 2e-8)):
            T = np.dtype(dt).type
            st = tuple(T(v) for v in f - weight_shift * W)
            out = kernels.node_psm(st, *(T(v) for v in F), T(omega_plus), T(omega_minus), b, *us, superpose, T(weight_shift))
            # computed in the storage type: float32 results are exact float32 values
            assert all(float(T(v)) == v for v in out[:Q])
            post = np.array(out[:Q], dtype=np.float64) + weight_shift * W
            assert np.abs(post - ref).max() < tol, (dt, np.abs(post - ref).max())
            assert np.abs(np.array(out[Q:], dtype=np.float64) - fref).max() < tol * 10, dt


def test_skip_wall_nodes_off_gives_same_fluid():
    """Updating the wall solid nodes like fluid (``skip_wall_nodes = False``, the timing switch)
    changes nothing in the fluid: their writes land only in ghost cells the copies overwrite."""
    g = geometry.test_cell(resolution=4)
    out = []
    for skip in (True, False):
        fl = Fluid(g.shape, 0.8, collision="trt", body_force=1e-5, solid=g.solid)
        fl.skip_wall_nodes = skip
        fl.step(12)
        rho, u = fl.fields()
        out.append((rho[g.solid == 0], u[:, g.solid == 0], fl.wall_force()))
    assert np.abs(out[0][0] - out[1][0]).max() < 1e-14
    assert np.abs(out[0][1] - out[1][1]).max() < 1e-14 * max(np.abs(out[0][1]).max(), 1e-12) + 1e-18
    assert np.allclose(out[0][2], out[1][2], rtol=1e-12, atol=0)


def test_short_fluid_gaps_merged_into_psm_runs_give_the_fluid_result():
    """Fluid runs of ≤ psm_merge_gap nodes between PSM runs go through the PSM update with B = 0:
    fewer runs, the same populations to round-off (1e-15 absolute) and the same force where B > 0."""
    shape = (8, 6, 40)
    tau = 1.0
    centres = [(4.0, 3.0, 6.0), (4.0, 3.0, 13.5), (4.0, 3.0, 21.0), (4.0, 3.0, 32.0)]
    eps, B, us = sphere_fields(shape, centres, 2.6, tau, velocities=[(0.0, 0.0, 0.01)] * 4)
    out = []
    for gap in (0, 8):
        fl = Fluid(shape, tau, collision="bgk", body_force=1e-5, psm=True)
        fl.psm_merge_gap = gap
        fl.set_psm(eps=eps, us=us)
        fl.step(6)
        psm = (fl.flags & 4) != 0
        out.append((np.stack(fl.f), fl.force[:, fl.B > 0].copy(), int(fl.nruns[psm].sum())))
    (fa, Fa, na), (fb, Fb, nb) = out
    assert nb < na
    assert np.abs(fa - fb).max() <= 1e-15
    assert np.abs(Fa - Fb).max() <= 1e-15
