"""Particles → nodes (PSM ε, B, u_s) and node momentum exchange → particle force/torque."""
import math

import numpy as np
import pytest

from solver.coupling.mapping import Coupler, NodeGrid, build_node_map, solid_fraction_field
from solver.lbm.psm import b_weight
from solver.coupling.units import LatticeUnits
from solver.errors import ParameterError

GRID = NodeGrid(24, 24, 24, o_x=2)


def _centres(rng, n, lo=9.0):
    return np.array([lo, lo, lo]) + rng.random((n, 3))


@pytest.mark.parametrize("R", [3.0, 4.0, 5.0])
def test_total_solid_volume_matches_sphere(R):
    """Σε vs 4/3πR³ over 12 random sub-node offsets of the centre.

    Tolerances (measured errors are ~5x smaller): linear approximation |ΔV|/V ≤ 5e-3 each, mean
    ≤ 1.5e-3 (the −0.084/R term makes it unbiased); exact sub-sampling (16³ per node)
    |ΔV|/V ≤ 1e-3.
    """
    rng = np.random.default_rng(int(R))
    V = 4.0 / 3.0 * math.pi * R ** 3
    lin, ex = [], []
    for c in _centres(rng, 12):
        lin.append(build_node_map(c[None], R, GRID).eps.sum() / V - 1.0)
        ex.append(build_node_map(c[None], R, GRID, method="exact", n_sub=16).eps.sum() / V - 1.0)
    lin, ex = np.array(lin), np.array(ex)
    assert np.abs(lin).max() <= 5e-3
    assert abs(lin.mean()) <= 1.5e-3
    assert np.abs(ex).max() <= 1e-3


@pytest.mark.parametrize("R", [3.0, 5.0])
def test_linear_vs_exact_per_node(R):
    """Per-node |ε_linear − ε_exact(32³)| ≤ 0.06 everywhere; RMS over the surface nodes ≤ 0.03
    (measured: max 0.050, RMS 0.023 at R = 3, 4, 5). Interior and exterior agree exactly."""
    rng = np.random.default_rng(7)
    c = _centres(rng, 1)
    a = solid_fraction_field(c, R, GRID)
    b = solid_fraction_field(c, R, GRID, method="exact", n_sub=32)
    d = a - b
    surface = ((a > 0) & (a < 1)) | ((b > 0) & (b < 1))
    assert np.abs(d).max() <= 0.06
    assert math.sqrt(np.mean(d[surface] ** 2)) <= 0.03
    assert np.all(d[~surface] == 0.0)


def test_exact_converges_with_subsampling():
    """Exact sub-sampling error shrinks with n_sub (R = 4): n_sub = 16 at least 2x better than 4."""
    rng = np.random.default_rng(3)
    V = 4.0 / 3.0 * math.pi * 64.0
    errs = {}
    for ns in (4, 16):
        errs[ns] = np.mean([abs(build_node_map(c[None], 4.0, GRID, method="exact", n_sub=ns)
                                .eps.sum() / V - 1) for c in _centres(rng, 8)])
    assert errs[16] * 2 <= errs[4]


@pytest.mark.parametrize("method", ["linear", "exact"])
def test_periodic_y_wraps(method):
    """A particle straddling y = 0 gives the field of the same particle shifted by s nodes in y,
    rolled back by s (agreement ≤ 1e-12 per node); y = −0.3 ≡ y = ny − 0.3 (≤ 1e-12: ny − 0.3 rounds)."""
    R, s = 4.0, 12
    c = np.array([[10.3, 0.7, 11.6]])
    c_mid = c + [0.0, s, 0.0]
    a = solid_fraction_field(c, R, GRID, method=method, n_sub=6)
    b = np.roll(solid_fraction_field(c_mid, R, GRID, method=method, n_sub=6), -s, axis=1)
    assert np.abs(a - b).max() <= 1e-12
    assert a[:, 0, :].sum() > 0 and a[:, -1, :].sum() > 0        # really straddles
    e = solid_fraction_field([[10.3, -0.3, 11.6]], R, GRID, method=method, n_sub=6)
    f = solid_fraction_field([[10.3, GRID.ny - 0.3, 11.6]], R, GRID, method=method, n_sub=6)
    assert np.abs(e - f).max() <= 1e-12 and e.sum() > 0


def test_z_wraps_only_when_periodic():
    """Periodic z: full volume kept across z = l; non-periodic: the part past the end is cut."""
    R = 4.0
    c = np.array([[10.2, 12.1, GRID.nz - 1.0]])
    full = build_node_map(c, R, GRID).eps.sum()
    cut = build_node_map(c, R, NodeGrid(24, 24, 24, o_x=2, periodic_z=False)).eps.sum()
    V = 4.0 / 3.0 * math.pi * R ** 3
    assert abs(full / V - 1) <= 5e-3
    assert cut < 0.8 * full


def test_x_clipped_and_mask_skips_wall_nodes():
    """x is clipped to the grid; solid_mask nodes get ε = 0 (the LBM does no PSM work there) and
    so B = 0 and no force share."""
    R = 4.0
    c = np.array([[R - 2.0 - 0.5, 12.0, 12.0]])      # overlaps the lower solid layers (o_x = 2)
    mask = np.zeros(GRID.shape, dtype=bool)
    mask[:2] = True
    m = build_node_map(c, R, GRID, solid_mask=mask)
    i = m.node // (GRID.ny * GRID.nz)
    assert i.min() == 0 and np.all(m.eps[i < 2] == 0.0) and m.eps[i >= 2].max() == 1.0
    m2 = build_node_map(c, R, GRID)
    assert (m2.node // (GRID.ny * GRID.nz))[m2.eps > 0].min() == 0
    assert m2.eps.sum() > m.eps.sum()
    cp = Coupler(GRID, 1.0)
    B, us = np.zeros(GRID.shape), np.zeros((3,) + GRID.shape)
    cp.scatter(m, np.ones((1, 3)), np.zeros((1, 3)), B, us)
    assert not B[:2].any() and not us[:, :2].any() and np.all(m.share[i < 2] == 0.0)
    F = np.ones((3,) + GRID.shape)
    F[:, :2] = np.nan                        # the LBM's force is not valid where B = 0
    f, t = cp.gather(m, F)
    assert np.all(np.isfinite(f)) and np.all(np.isfinite(t))


def test_node_lists_independent_of_domain_size():
    """Particle work ∝ particles: the same particle in a 4x larger domain has identical lists."""
    c = np.array([[10.4, 11.2, 12.9]])
    a = build_node_map(c, 4.0, GRID)
    b = build_node_map(c, 4.0, NodeGrid(24, 48, 48, o_x=2))
    assert a.n_entries == b.n_entries
    assert np.array_equal(a.eps, b.eps)
    assert np.count_nonzero(a.eps) <= a.n_entries < 1.1 * (4.0 / 3.0 * math.pi * 4.5 ** 3)
    lines = a.lines(GRID)
    i, j, k = np.unravel_index(a.node, GRID.shape)
    assert np.array_equal(lines, np.unique(i * GRID.ny + j))


def _fields(grid, layout="last"):
    shp = grid.shape + (3,) if layout == "last" else (3,) + grid.shape
    return np.zeros(grid.shape), np.zeros(shp)


def test_scatter_B_and_solid_velocity():
    """Single-particle nodes: B = b_weight(ε, τ), u_s = v + ω × r (≤ 1e-14); shared nodes: ε summed
    and capped at 1, u_s the ε-weighted mean, shares add to 1 exactly."""
    tau = 0.8
    pos = np.array([[8.0, 8.0, 9.0], [8.0, 8.0, 15.5]])      # 6.5 apart, R = 3.5 → overlap
    R = 3.5
    vel = np.array([[1e-3, -2e-3, 3e-3], [0.0, 1e-3, -1e-3]])
    omg = np.array([[1e-4, 2e-4, -3e-4], [-2e-4, 0.0, 1e-4]])
    cp = Coupler(GRID, tau)
    m = build_node_map(pos, R, GRID)
    B, us = _fields(GRID)
    cp.scatter(m, vel, omg, B, us)
    Bf, usf = B.reshape(-1), us.reshape(-1, 3)
    owner = np.repeat([0, 1], np.diff(m.offsets))
    shared = np.isin(m.node, m.node[owner == 0]) & np.isin(m.node, m.node[owner == 1])
    assert shared.sum() > 0
    ush = vel[owner] + np.cross(omg[owner], m.rel)
    single = ~shared & (m.eps > 0)
    assert np.abs(Bf[m.node[single]] - b_weight(m.eps[single], tau)).max() <= 1e-14
    assert np.abs(usf[m.node[single]] - ush[single]).max() <= 1e-14
    assert np.all(m.share[single] == 1.0)
    for node in np.unique(m.node[shared]):
        sel = m.node == node
        es = m.eps[sel].sum()
        assert Bf[node] == pytest.approx(float(b_weight(min(es, 1.0), tau)), abs=1e-14)
        assert np.abs(usf[node] - (m.eps[sel, None] * ush[sel]).sum(0) / es).max() <= 1e-14
        assert m.share[sel].sum() == pytest.approx(1.0, abs=1e-15)
    assert cp.solid_fraction().max() == 1.0
    assert np.all(Bf[np.setdiff1d(np.arange(GRID.size), m.node)] == 0.0)


def test_force_torque_split_conserves():
    """Random per-node force field, three particles two of which share nodes:
    Σ_p F_p = Σ_covered F_node and Σ_p (T_p + x_p × F_p) = Σ_covered x_node × F_node (rel 1e-12)."""
    rng = np.random.default_rng(11)
    pos = np.array([[8.0, 8.0, 9.0], [8.3, 9.1, 15.0], [16.0, 14.0, 12.0]])
    R = 3.5
    cp = Coupler(GRID, 1.0)
    m = build_node_map(pos, R, GRID)
    B, us = _fields(GRID)
    cp.scatter(m, np.zeros((3, 3)), np.zeros((3, 3)), B, us)
    F = rng.standard_normal(GRID.shape + (3,))
    f, t = cp.gather(m, F)
    covered = np.unique(m.node[m.eps > 0])
    Fc = F.reshape(-1, 3)[covered]
    assert np.allclose(f.sum(0), Fc.sum(0), rtol=1e-12, atol=1e-12)
    xs, ys, zs = GRID.node_centres()
    i, j, k = np.unravel_index(covered, GRID.shape)
    xn = np.stack([xs[i], ys[j], zs[k]], axis=1)
    total_T = (t + np.cross(pos, f)).sum(0)
    assert np.allclose(total_T, np.cross(xn, Fc).sum(0), rtol=1e-12, atol=1e-10)
    # each particle gets exactly its ε share of every node it covers
    owner = np.repeat(np.arange(3), np.diff(m.offsets))
    assert len(np.unique(owner[(m.share < 1) & (m.share > 0)])) == 2


def test_uniform_field_gives_share_weighted_count_and_no_torque_for_symmetric():
    """F_node = f everywhere on a lone particle centred on a node corner: F_p = N_nodes f exactly
    (shares 1), torque ≈ 0 (symmetric node set, ≤ 1e-12)."""
    cp = Coupler(GRID, 1.0)
    m = build_node_map([[10.0 - 2.0, 12.0, 12.0]], 4.0, GRID)   # x = 8 → node faces (o_x = 2)
    B, us = _fields(GRID)
    cp.scatter(m, np.zeros((1, 3)), np.zeros((1, 3)), B, us)
    F = np.broadcast_to(np.array([1.0, -2.0, 0.5]), GRID.shape + (3,)).copy()
    f, t = cp.gather(m, F)
    assert np.array_equal(f[0], np.count_nonzero(m.eps) * np.array([1.0, -2.0, 0.5]))
    assert np.abs(t).max() <= 1e-12


def test_layouts_agree_and_clear_resets():
    """(nx,ny,nz,3) and (3,nx,ny,nz) layouts give identical B, u_s, F, T; clear() zeros them all."""
    rng = np.random.default_rng(5)
    pos = np.array([[8.0, 1.0, 9.0], [9.0, 6.5, 12.0]])
    vel, omg = rng.standard_normal((2, 3)) * 1e-3, rng.standard_normal((2, 3)) * 1e-4
    F = rng.standard_normal(GRID.shape + (3,))
    out = {}
    for layout in ("last", "first"):
        cp = Coupler(GRID, 1.0)
        m = build_node_map(pos, 4.0, GRID)
        B, us = _fields(GRID, layout)
        Fl = F if layout == "last" else np.ascontiguousarray(np.moveaxis(F, -1, 0))
        cp.scatter(m, vel, omg, B, us)
        us_last = us if layout == "last" else np.moveaxis(us, 0, -1)
        out[layout] = (B.copy(), us_last.copy(), *cp.gather(m, Fl))
        Fl2 = Fl.copy()
        cp.clear(m, B, us, Fl2)
        assert not B.any() and not us.any() and not cp.eps_sum.any()
        F2 = Fl2 if layout == "last" else np.moveaxis(Fl2, 0, -1)
        assert not F2.reshape(-1, 3)[m.node].any()
        assert np.count_nonzero(F2) == F.size - 3 * len(np.unique(m.node))   # all mapped nodes
    for a, b in zip(out["last"], out["first"]):
        assert np.array_equal(a, b)


def test_repeatable_after_clear():
    """scatter → clear → scatter gives bit-identical B (the clear leaves no residue)."""
    cp = Coupler(GRID, 0.9)
    pos = np.array([[8.0, 8.0, 9.0], [8.0, 8.0, 15.0]])
    B, us = _fields(GRID)
    m = build_node_map(pos, 3.5, GRID)
    cp.scatter(m, np.ones((2, 3)) * 1e-3, np.zeros((2, 3)), B, us)
    B1 = B.copy()
    cp.clear(m, B, us)
    m = build_node_map(pos, 3.5, GRID)
    cp.scatter(m, np.ones((2, 3)) * 1e-3, np.zeros((2, 3)), B, us)
    assert np.array_equal(B, B1)


def test_bad_inputs_raise_parameter_error():
    with pytest.raises(ParameterError) as e:
        build_node_map([[5.0, 5.0, 5.0]], 4.0, NodeGrid(12, 8, 24))
    assert e.value.field == "h"
    with pytest.raises(ParameterError):
        build_node_map([[5.0, 5.0, 5.0]], 4.0, GRID, method="cubic")
    with pytest.raises(ParameterError):
        Coupler(GRID, 0.5)
    with pytest.raises(ParameterError):
        Coupler(GRID, 1.0).scatter(build_node_map([[8, 8, 8]], 3.0, GRID), np.zeros((1, 3)),
                                   np.zeros((1, 3)), np.zeros(10), np.zeros(GRID.shape + (3,)))


def test_units_stokes_drag_round_trip():
    """F = 6πρνRu in lattice units converts to 6πρνRu in SI through force_scale = ρδx⁴/δt²
    (rel 1e-12); torque_scale = force_scale·δx."""
    d, N, nu, rho = 5e-6, 10, 1e-6, 1000.0
    dx = d / N
    nu_lu = 1.0 / 6.0
    dt = nu_lu * dx * dx / nu
    u = LatticeUnits(dx, dt, rho)
    v_si = 0.05
    F_lu = 6 * math.pi * nu_lu * (d / 2 / dx) * float(u.velocity_to_lu(v_si))
    assert float(u.force_to_si(F_lu)) == pytest.approx(6 * math.pi * rho * nu * d / 2 * v_si, rel=1e-12)
    assert u.torque_scale == pytest.approx(u.force_scale * dx, rel=1e-15)
    assert float(u.velocity_to_si(u.velocity_to_lu(v_si))) == pytest.approx(v_si, rel=1e-15)
    with pytest.raises(ParameterError):
        LatticeUnits(0.0, dt, rho)


from hypothesis import given, settings, strategies as st


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(st.floats(3.0, 14.0), st.floats(-2.0, 26.0), st.floats(-2.0, 26.0)),
                min_size=1, max_size=4),
       st.floats(2.0, 4.5), st.integers(0, 2 ** 31 - 1))
def test_split_conservation_property(centres, R, seed):
    """Any 1–4 particles (overlapping allowed, across the periodic y and z ends): shares at each
    node add to 1 (≤ 1e-14), Σ_p F_p = Σ_covered F_node (≤ 1e-11 abs), B ∈ (0, 1], u_s of a
    common rigid translation is that translation (≤ 1e-15)."""
    pos = np.array(centres)
    rng = np.random.default_rng(seed)
    cp = Coupler(GRID, 0.7)
    m = build_node_map(pos, R, GRID)
    B, us = np.zeros(GRID.shape), np.zeros((3,) + GRID.shape)
    v = np.array([1e-3, -2e-3, 5e-4])
    cp.scatter(m, np.tile(v, (len(pos), 1)), np.zeros((len(pos), 3)), B, us)
    tot = np.zeros(GRID.size)
    np.add.at(tot, m.node, m.share)
    cov = np.unique(m.node[m.eps > 0])
    assert np.abs(tot[cov] - 1.0).max() <= 1e-14
    Bf = B.reshape(-1)
    assert Bf[cov].min() > 0 and Bf.max() <= 1.0
    assert np.abs(us.reshape(3, -1)[:, cov] - v[:, None]).max() <= 1e-15
    F = rng.standard_normal((3,) + GRID.shape)
    f, _ = cp.gather(m, F)
    assert np.abs(f.sum(0) - F.reshape(3, -1)[:, cov].sum(1)).max() <= 1e-11


def test_local_fluid_velocity_is_eps_weighted_mean():
    """Uniform field → that value (≤ 1e-15); linear shear u_z = γ x → γ x_p for a sphere (the
    ε-weighted mean of a linear field over a symmetric node set; ≤ 2 % at R = 4 off-lattice)."""
    cp = Coupler(GRID, 1.0)
    m = build_node_map([[9.3, 11.7, 12.2], [14.0, 3.0, 20.0]], 4.0, GRID)
    u = np.zeros((3,) + GRID.shape)
    u[0], u[1], u[2] = 1e-3, -2e-3, 3e-3
    assert np.abs(cp.local_fluid_velocity(m, u) - [1e-3, -2e-3, 3e-3]).max() <= 1e-15
    xs = GRID.node_centres()[0]
    u[:] = 0.0
    u[2] = 1e-3 * xs[:, None, None]
    got = cp.local_fluid_velocity(m, u)[:, 2]
    assert np.allclose(got, 1e-3 * np.array([9.3, 14.0]), rtol=0.02)


def _brute_eps(pos, R, grid, mask=None):
    """Reference Σ_p ε_p per node: every node of the grid against every particle (minimum image
    in y and z), ε = clamp(R − 0.084/R + ½ − r, 0, 1); no bounding boxes, no segments."""
    xs, ys, zs = grid.node_centres()
    X, Y, Z = np.meshgrid(xs, ys, zs, indexing="ij")
    tot = np.zeros(grid.shape)
    for c in np.atleast_2d(pos):
        dy = Y - c[1]
        dy -= grid.ny * np.floor(dy / grid.ny + 0.5)
        dz = Z - c[2]
        dz -= grid.nz * np.floor(dz / grid.nz + 0.5)
        r = np.sqrt((X - c[0]) ** 2 + dy ** 2 + dz ** 2)
        e = np.clip(R - 0.084 / R + 0.5 - r, 0.0, 1.0)
        if mask is not None:
            e[mask] = 0.0
        tot += e
    return tot


def test_eps_sum_matches_brute_force_reference():
    """Σε per node from the segment map (and Coupler.solid_fraction after a scatter) equals the
    all-nodes × all-particles reference within 1e-12 (rounding of r only), for 6 overlapping
    particles across the periodic y and z ends and a masked wall layer; B = b_weight(min(Σε, 1))."""
    rng = np.random.default_rng(21)
    R = 3.3
    pos = np.column_stack([rng.uniform(4, 20, 6), rng.uniform(-2, 26, 6), rng.uniform(-2, 26, 6)])
    pos[1] = pos[0] + [0.0, 5.0, 2.0]            # a pair sharing nodes
    mask = np.zeros(GRID.shape, dtype=bool)
    mask[:3] = True
    m = build_node_map(pos, R, GRID, solid_mask=mask)
    got = np.zeros(GRID.size)
    np.add.at(got, m.node, m.eps)
    ref = _brute_eps(pos, R, GRID, mask)
    assert np.abs(got.reshape(GRID.shape) - ref).max() <= 1e-12
    cp = Coupler(GRID, 0.8)
    B, us = np.zeros(GRID.shape), np.zeros((3,) + GRID.shape)
    cp.scatter(m, np.zeros((6, 3)), np.zeros((6, 3)), B, us)
    assert np.abs(cp.solid_fraction() - np.minimum(ref, 1.0)).max() <= 1e-12
    assert np.abs(B - b_weight(np.minimum(ref, 1.0), 0.8)).max() <= 1e-12
    cp.clear(m, B, us)
    assert not cp.solid_fraction().any() and not B.any() and not us.any()


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(st.floats(3.0, 14.0), st.floats(-2.0, 26.0), st.floats(-2.0, 26.0)),
                min_size=2, max_size=6),
       st.floats(2.0, 4.5), st.sampled_from(["linear", "exact"]))
def test_near_flags_cover_every_shared_node_and_change_no_bit(centres, R, method):
    """A particle not flagged ``near`` shares none of its nodes with another particle (checked
    against the map itself), and scattering with the computed flags gives bit-identical B, u_s
    and shares to scattering with every particle flagged (the Σε-workspace path for all)."""
    pos = np.array(centres)
    m = build_node_map(pos, R, GRID, method=method, n_sub=4)
    owner = np.repeat(np.arange(len(pos)), np.diff(m.offsets))
    node = m.node
    for p in np.flatnonzero(m.near == 0):
        assert not np.isin(node[owner == p], node[owner != p]).any()
    rng = np.random.default_rng(len(pos))
    vel, omg = rng.standard_normal((len(pos), 3)) * 1e-3, rng.standard_normal((len(pos), 3)) * 1e-4
    out = []
    for flags in (m.near.copy(), np.ones_like(m.near)):
        mm = build_node_map(pos, R, GRID, method=method, n_sub=4)
        mm.near[:] = flags
        cp = Coupler(GRID, 0.9)
        B, us = np.zeros(GRID.shape), np.zeros((3,) + GRID.shape)
        cp.scatter(mm, vel, omg, B, us)
        out.append((B, us, mm.share))
        cp.clear(mm, B, us)
        assert not B.any() and not us.any() and not cp.eps_sum.any()
    for a, b in zip(*out):
        assert np.array_equal(a, b)


def test_near_flags_pairs_and_wraps():
    """Two spheres of R = 3 (r_out = 3.472) at centre distance 6.9 are near, at 7.0 not; the same
    across the periodic z end (wrap) and y end."""
    R = 3.0
    for d, want in ((6.9, 1), (7.0, 0)):
        m = build_node_map([[10.0, 10.0, 10.0], [10.0, 10.0, 10.0 + d]], R, GRID)
        assert list(m.near) == [want, want]
        m = build_node_map([[10.0, 10.0, 1.0], [10.0, 10.0, 1.0 - d + GRID.nz]], R, GRID)
        assert list(m.near) == [want, want]
        m = build_node_map([[10.0, 0.5, 10.0], [10.0, 0.5 + GRID.ny - d, 10.0]], R, GRID)
        assert list(m.near) == [want, want]
    assert list(build_node_map([[10.0, 10.0, 10.0], [10.0, 10.0, 20.0]], R,
                               NodeGrid(24, 24, 24, o_x=2, periodic_z=False)).near) == [0, 0]


def test_zick_homsy_case_maps_its_sphere_with_the_production_mapping(monkeypatch):
    """The Zick & Homsy verification checks the ε and B a trial uses: its sphere goes through
    the coupling's build_node_map and Coupler.scatter, not a verification-only copy."""
    from solver.coupling import mapping
    from solver.verification import sphere_array as vlbm
    calls = []
    real = mapping.build_node_map

    def counting(*a, **k):
        calls.append(k.get("method", "linear"))
        return real(*a, **k)

    monkeypatch.setattr(mapping, "build_node_map", counting)
    rec = vlbm.sphere_drag(c=0.125, resolution=4, max_steps=200)
    assert calls == ["linear"]
    assert rec.details["steps"] == 200


def test_zick_homsy_fields_are_those_of_the_coupler():
    """The case's (ε, B, u_s) equal what Coupler.scatter writes for the same resting sphere, and
    B is the one weighting b_weight(min(Σε, 1), τ)."""
    from solver.verification.sphere_array import mapped_sphere_fields, sphere_array_box
    L, a = sphere_array_box(0.216, 6)
    eps, B, us = mapped_sphere_fields(L, a, 0.8)
    grid = NodeGrid(L, L, L)
    m = build_node_map([(L / 2, L / 2, L / 2)], a, grid)
    ref = np.zeros(grid.size)
    np.add.at(ref, m.node, m.eps)
    assert np.array_equal(eps.reshape(-1), np.minimum(ref, 1.0))
    assert np.array_equal(B.reshape(-1), np.where(ref > 0, b_weight(np.minimum(ref, 1.0), 0.8), 0.0))
    assert not us.any()


def test_wrapped_axis_needs_one_visiting_diameter():
    """A periodic axis is long enough when no line meets the particle twice: ny > 2 r_out with
    r_out = R + ½ − 0.084/R (linear ε) or R + √3/2 (sub-sampled); the d/δx 6, c = 0.216 sphere
    array box (8 nodes, R = 2.98) fits, and the ε it maps is the whole sphere's."""
    R = 2.98
    grid = NodeGrid(8, 8, 8)
    m = build_node_map([(4.0, 4.0, 4.0)], R, grid)
    big = build_node_map([(8.0, 8.0, 8.0)], R, NodeGrid(16, 16, 16))
    assert m.eps.sum() == pytest.approx(big.eps.sum(), rel=1e-14)
    r_out = R + 0.5 - 0.084 / R             # 3.45: 2 r_out = 6.90
    build_node_map([(4.0, 3.5, 4.0)], R, NodeGrid(8, 7, 8))
    with pytest.raises(ParameterError, match="^h"):
        build_node_map([(4.0, 3.5, 4.0)], R, NodeGrid(8, int(2 * r_out), 8))
    with pytest.raises(ParameterError, match="^h"):    # 2 (R + √3/2) = 7.69
        build_node_map([(4.0, 3.5, 4.0)], R, NodeGrid(8, 7, 8), method="exact")
    with pytest.raises(ParameterError, match="^l"):
        build_node_map([(4.0, 4.0, 3.5)], R, NodeGrid(8, 8, 6))


@pytest.mark.parametrize("layout", ["last", "first"])
def test_gather_and_clear_is_gather_then_clear_bit_for_bit(layout):
    """The step's fused end pass gives the force and torque bits of gather() and leaves B, u_s and
    the Σε workspace as clear() does (zero everywhere), with shared nodes and a wrapped particle."""
    rng = np.random.default_rng(11)
    pos = np.array([[8.0, 1.0, 9.0], [9.0, 6.5, 12.0], [9.5, 9.0, 13.0], [12.0, 12.0, 23.5]])
    vel, omg = rng.standard_normal((4, 3)) * 1e-3, rng.standard_normal((4, 3)) * 1e-4
    F = rng.standard_normal(GRID.shape + (3,))
    if layout == "first":
        F = np.ascontiguousarray(np.moveaxis(F, -1, 0))
    res = []
    for fused in (False, True):
        cp = Coupler(GRID, 1.0)
        m = build_node_map(pos, 4.0, GRID)
        B, us = _fields(GRID, layout)
        cp.scatter(m, vel, omg, B, us)
        assert (m.near == 1).any() and ((m.share > 0) & (m.share < 1)).any()
        eps = cp.solid_fraction()
        if fused:
            ft = cp.gather_and_clear(m, F, B, us)
        else:
            ft = cp.gather(m, F)
            cp.clear(m, B, us)
        assert not B.any() and not us.any() and not cp.eps_sum.any()
        res.append(ft)
    assert np.array_equal(res[0][0], res[1][0]) and np.array_equal(res[0][1], res[1][1])
    assert np.array_equal(cp.solid_fraction(), eps)      # the map's ε stays readable
    cp.forget(m)
    assert not cp.solid_fraction().any()


def test_wall_lines_mask_read_only_where_walls_are():
    """Reading the wall mask only on lines that hold a wall node gives the map of reading it
    everywhere (ε = 0 on wall nodes, elsewhere untouched)."""
    from solver.coupling.mapping import wall_lines_of
    mask = np.zeros(GRID.shape, dtype=np.uint8)
    mask[:2] = 1
    mask[5, 3:7, 10:13] = 1                      # a ridge-like block on a few lines
    wl = wall_lines_of(mask, GRID)
    assert wl.sum() == 2 * GRID.ny + 4
    pos = np.array([[5.0, 5.0, 11.0], [3.0, 15.0, 12.0]])
    a = build_node_map(pos, 4.0, GRID, solid_mask=mask)
    b = build_node_map(pos, 4.0, GRID, solid_mask=mask, wall_lines=wl)
    assert np.array_equal(a.eps, b.eps) and np.array_equal(a.node, b.node)
    assert np.all(a.eps[mask.reshape(-1)[a.node] == 1] == 0.0)
    assert (a.eps[mask.reshape(-1)[a.node] == 0] > 0).any()
    with pytest.raises(ParameterError, match="wall_lines"):
        build_node_map(pos, 4.0, GRID, solid_mask=mask, wall_lines=wl[:-1])


def test_tclb_rule_reach_plain_mean_and_whole_node_force():
    """mapping "tclb" (the paper's own code's rule, an ablation): a particle takes part at every
    node within R + √3 of its centre; at a node with Σε > 0, u_s is the plain mean of the
    velocities v + ω × r of the particles taking part (covering it or not) and each receives the
    node's whole force. A lone particle's B, u_s, force and torque equal the production rule's
    (≤ 1e-14 relative); a close pair's forces add to more than the nodes' (counted once per
    particle) and each particle's force is the sum of the node forces where it takes part."""
    tau = 1.0
    R = 3.5
    rng = np.random.default_rng(5)
    F = rng.standard_normal(GRID.shape + (3,))
    # lone particle: the same numbers as the production rule
    one = np.array([[9.3, 10.1, 11.7]])
    v1, w1 = np.array([[1e-3, -2e-3, 3e-3]]), np.array([[1e-4, 2e-4, -3e-4]])
    out = {}
    for method in ("linear", "tclb"):
        cp = Coupler(GRID, tau)
        m = build_node_map(one, R, GRID, method=method)
        B, us = _fields(GRID)
        cp.scatter(m, v1, w1, B, us)
        out[method] = (B.copy(), us.copy(), *cp.gather(m, F), m)
    (Bl, ul, fl, tl, ml), (Bt, ut, ft, tt, mt) = out["linear"], out["tclb"]
    assert mt.n_entries > ml.n_entries                    # the wider reach, ε = 0 out there
    r = np.linalg.norm(mt.rel, axis=1)
    assert r.max() < R + math.sqrt(3) and np.all(mt.eps[r > R + 0.5] == 0.0)
    assert np.array_equal(Bl, Bt) and np.abs(ul - ut).max() <= 1e-14 * np.abs(ul).max()
    assert np.allclose(ft, fl, rtol=1e-14, atol=0) and np.allclose(tt, tl, rtol=1e-13, atol=1e-15)
    # a pair 7.5 apart (gap 0.5): nodes of each within √3 of the other's surface
    pos = np.array([[9.0, 10.0, 8.0], [9.0, 10.0, 15.5]])
    vel = np.array([[0.0, 0.0, 1e-3], [0.0, 0.0, 3e-3]])
    cp = Coupler(GRID, tau)
    m = build_node_map(pos, R, GRID, method="tclb")
    B, us = _fields(GRID)
    cp.scatter(m, vel, np.zeros((2, 3)), B, us)
    Bf, usf = B.reshape(-1), us.reshape(-1, 3)
    owner = np.repeat([0, 1], np.diff(m.offsets))
    both = np.intersect1d(m.node[owner == 0], m.node[owner == 1])
    covered = both[Bf[both] > 0]
    assert len(covered) > 0
    assert np.allclose(usf[covered, 2], 2e-3, rtol=1e-14)            # the plain mean
    f, _ = cp.gather(m, F)
    Ff = F.reshape(-1, 3)
    for p in (0, 1):
        nodes = m.node[(owner == p) & (m.share == 1.0)]
        assert np.all(Bf[nodes] > 0) and np.allclose(f[p], Ff[nodes].sum(0), rtol=1e-12)
    once = np.unique(m.node[m.share == 1.0])
    assert not np.allclose(f.sum(0), Ff[once].sum(0), rtol=1e-6)     # the shared nodes twice
    cp.clear(m, B, us)
    assert not B.any() and not us.any() and not cp.eps_sum.any() and not cp._count.any()


def test_tclb_split_keeps_tclb_reach_and_velocity_and_counts_the_force_once():
    """mapping "tclb_split" (the ablation that isolates tclb's force count): for a close pair
    (gap 0.5) B and u_s are bit-identical to "tclb"'s (its reach and plain-mean velocity); each
    entry's share is ε_p / Σε (0 where the particle does not cover the node), so the pair's
    forces add to the covered nodes' force counted once (≤ 1e-12 relative), as "linear"'s do."""
    tau, R = 1.0, 3.5
    F = np.random.default_rng(6).standard_normal(GRID.shape + (3,))
    pos = np.array([[9.0, 10.0, 8.0], [9.0, 10.0, 15.5]])
    vel = np.array([[0.0, 0.0, 1e-3], [0.0, 0.0, 3e-3]])
    got = {}
    for method in ("tclb", "tclb_split", "linear"):
        cp = Coupler(GRID, tau)
        m = build_node_map(pos, R, GRID, method=method)
        B, us = _fields(GRID)
        cp.scatter(m, vel, np.zeros((2, 3)), B, us)
        got[method] = (B.copy(), us.copy(), cp.gather(m, F)[0], m)
        cp.clear(m, B, us)
        assert not B.any() and not us.any() and not cp.eps_sum.any()
    (Bt, ut, ft, mt), (Bs, us_, fs, ms) = got["tclb"], got["tclb_split"]
    assert np.array_equal(Bt, Bs) and np.array_equal(ut, us_)
    assert np.array_equal(mt.node, ms.node) and np.array_equal(mt.eps, ms.eps)
    Bf, Ff = Bs.reshape(-1), F.reshape(-1, 3)
    covered = np.unique(ms.node[Bf[ms.node] > 0])
    assert np.allclose(fs.sum(0), Ff[covered].sum(0), rtol=1e-12, atol=0)
    assert np.allclose(fs.sum(0), got["linear"][2].sum(0), rtol=1e-12, atol=0)
    assert not np.allclose(ft.sum(0), fs.sum(0), rtol=1e-6, atol=0)
    sums = np.zeros(GRID.size)
    np.add.at(sums, ms.node, ms.eps)
    sel = ms.eps > 0
    assert np.allclose(ms.share[sel], ms.eps[sel] / sums[ms.node[sel]], rtol=1e-15)
    assert np.all(ms.share[ms.eps == 0] == 0)
