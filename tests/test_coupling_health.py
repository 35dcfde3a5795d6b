"""Failure detection: NaN/Inf, lattice Mach > 0.3, a fluid node's |ρ − 1| > 0.5, overlap > 5 % of d (pairs across periodic y,
walls, ridges)."""
import math

import numpy as np

from solver.trial.health import (check_finite, mach_problem, check_overlap, density_problem,
                                    diagnose, lattice_mach, max_overlaps)

R, H = 0.5, 15.0


def test_finite_check_names_the_array():
    assert check_finite(f=np.ones(4), pos=np.zeros((2, 3))) is None
    bad = np.ones((3, 4))
    bad[1, 2] = np.inf
    msg = check_finite(f=np.ones(4), vel=bad)
    assert "vel" in msg and "1 of 12" in msg


def test_mach_both_layouts_and_nan():
    """Ma = max|u|·√3 (rel 1e-14) for (3, …) and (…, 3) layouts; NaN fails the check."""
    u = np.zeros((3, 4, 5, 6))
    u[2, 1, 2, 3] = 0.1
    u[0, 1, 2, 3] = -0.05
    ma = math.sqrt(0.1 ** 2 + 0.05 ** 2) * math.sqrt(3)
    assert abs(lattice_mach(u) - ma) <= 1e-14 * ma
    assert abs(lattice_mach(np.moveaxis(u, 0, -1)) - ma) <= 1e-14 * ma
    assert mach_problem(u) is None
    u[1, 0, 0, 0] = 0.2
    assert "Mach" in mach_problem(u)
    u[1, 0, 0, 0] = np.nan
    assert mach_problem(u) is not None


def test_density_check_reads_fluid_nodes_only_and_names_the_node():
    """|ρ − 1| ≤ 0.8 passes (a 0.1 excursion next to a contact, a 0.51 transient); 0.15 at a
    fluid node fails with that node named; the same value at a wall solid node (which reports
    ρ = 1 or anything) is ignored, and a NaN at a fluid node fails."""
    rho = np.ones((3, 4, 5))
    solid = np.zeros(rho.shape, np.uint8)
    rho[1, 2, 3] = 1.1
    rho[2, 3, 4] = 0.49
    assert density_problem(rho, solid) is None
    rho[0, 1, 2] = 0.15
    msg = density_problem(rho, solid)
    assert "0.15" in msg and "(0, 1, 2)" in msg and "1 ± 0.8" in msg
    solid[0, 1, 2] = 1
    assert density_problem(rho, solid) is None
    rho[2, 0, 0] = np.nan
    assert "(2, 0, 0)" in density_problem(rho, solid)


def test_density_bound_leaves_out_the_nodes_a_particle_covers_fully():
    """design §8 item 13: at a node marked interior (B = 1) ρ 1.9 passes, where the same value
    at a partly covered or free node fails; an interior node fails only when its density is not
    positive (or NaN), with that node named; wall solid nodes stay out of both."""
    from solver.trial.health import density_failure
    rho = np.ones((3, 4, 5))
    solid = np.zeros(rho.shape, np.uint8)
    interior = np.zeros(rho.shape, bool)
    interior[1, 1, 1] = True
    rho[1, 1, 1] = 1.9
    assert density_problem(rho, solid, interior=interior) is None
    assert "(1, 1, 1)" in density_problem(rho, solid)
    rho[1, 1, 2] = 1.85
    msg, node = density_failure(rho, solid, interior=interior)
    assert node == (1, 1, 2) and msg.startswith("local fluid density 1.85")
    rho[1, 1, 2] = 1.0
    for bad in (0.0, -0.2, np.nan):
        rho[1, 1, 1] = bad
        msg, node = density_failure(rho, solid, interior=interior)
        assert node == (1, 1, 1) and "inside a particle is not positive" in msg, msg
    solid[1, 1, 1] = 1
    assert density_problem(rho, solid, interior=interior) is None


def test_overlap_pairs_across_periodic_y():
    """Two particles at y = 0.01 and y = H − 0.02 with Δx = Δz = 0: distance 0.03 → overlap
    0.97 d found across the boundary; 4 % of d passes, 6 % fails."""
    pos = np.array([[1.0, 0.01, 5.0], [1.0, H - 0.02, 5.0]])
    pp, pair, _, _ = max_overlaps(pos, R, H, 0.0, 1.9)
    assert abs(pp - (1.0 - 0.03)) <= 1e-12 and set(pair) == {0, 1}
    for frac, ok in ((0.04, True), (0.06, False)):
        pos = np.array([[0.95, 0.3, 5.0], [0.95, 0.3 - (1.0 - frac), 5.0], [0.95, 7.0, 9.0]])
        assert (check_overlap(pos, R, H, 0.0, 1.9) is None) == ok


def test_wall_and_ridge_overlap():
    """Lower plane: centre at x = R − 0.06 → 6 % of d; a ridge box (y spanning all h) entered by 0.07 d."""
    pos = np.array([[R - 0.06, 3.0, 5.0]])
    assert "wall" in check_overlap(pos, R, H, 0.0, 1.9)
    assert check_overlap(np.array([[R - 0.03, 3.0, 5.0]]), R, H, 0.0, 1.9) is None
    ridge = np.array([[0.0, 0.1, 0.0, H, 1.5, 2.5]])
    pos = np.array([[0.1 + R - 0.07, 7.0, 2.0]])          # sitting 0.07 d into the ridge top
    _, _, pw, who = max_overlaps(pos, R, H, 0.0, 1.9, ridge)
    assert abs(pw - 0.07) <= 1e-12 and who == 0
    assert diagnose(pos=pos, radius=R, h=H, x_hi=1.9, obstacles=ridge) is not None
    assert diagnose(arrays={"x": np.zeros(3)}, u_lu=np.zeros((3, 2, 2, 2)),
                    pos=np.array([[0.95, 1.0, 1.0]]), radius=R, h=H, x_hi=1.9) is None
