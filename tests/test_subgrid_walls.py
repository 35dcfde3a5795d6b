"""Sub-grid walls (interpolated bounce-back): plane Poiseuille at non-integer widths, the
aperture of the ridged cell, mass, and the scene key's refusals.

Measures (lattice units): the steady profile u_z at the fluid nodes against the analytic
G x (W − x)/(2ν) at the same nodes — the largest deviation relative to the peak, and the flow
rate Σ_nodes u_z against Σ_nodes of the analytic profile; the hydraulic width is the distance
between the zeros of the parabola fitted through the lattice profile.
"""
import numpy as np
import pytest

from solver.errors import ParameterError
from solver.lbm import subgrid
from solver.lbm.fluid import Fluid
from solver.lbm.geometry import test_cell as make_cell

G = 1e-6
NU = 1.0 / 6.0            # BGK τ = 1


def _plates(W, ny=3, nz=3):
    boxes = subgrid.periodic_boxes([(-1e9, 0.0, -1e9, 1e9, -1e9, 1e9),
                                    (W, 1e9, -1e9, 1e9, -1e9, 1e9)], ny, nz)
    shape = (int(np.floor(W)) + 2, ny, nz)
    solid = subgrid.solid_mask(shape, 1, boxes)
    return solid, subgrid.wall_link_fractions(solid, 1, boxes)


def _steady(solid, wf, steps):
    fl = Fluid(solid.shape, 1.0, collision="bgk", body_force=G, solid=solid, wall_fractions=wf)
    m0 = fl.total_mass()
    fl.step(steps)
    return fl, m0


def _profile_errors(W, steps_factor=12.0):
    solid, wf = _plates(W)
    fl, m0 = _steady(solid, wf, int(steps_factor * W * W))
    _, u = fl.fields()
    fluid = solid[:, 0, 0] == 0
    x = (np.arange(solid.shape[0]) + 0.5 - 1)[fluid]
    uz = u[2, :, 1, 1][fluid]
    ua = G / (2 * NU) * x * (W - x)
    roots = np.sort(np.roots(np.polyfit(x, uz, 2)).real)
    return (np.abs(uz - ua).max() / ua.max(), uz.sum() / ua.sum() - 1.0, roots[1] - roots[0],
            fl.total_mass() / m0 - 1.0)


@pytest.mark.parametrize("W", [10.8, 13.5])
def test_poiseuille_between_plates_at_non_integer_width_within_one_percent(W):
    prof, flow, width, _ = _profile_errors(W)
    assert prof < 0.01 and abs(flow) < 0.01
    assert abs(width - W) < 0.05


def test_bouzidi_linear_misses_one_percent_at_bgk_tau_one():
    """The plain linear interpolation (Bouzidi) at q = 0.3 leaves a slip of > 1 % at BGK τ = 1:
    the reason the production scheme has weights exact for the parabola."""
    W = 10.8
    boxes = subgrid.periodic_boxes([(-1e9, 0.0, -1e9, 1e9, -1e9, 1e9),
                                    (W, 1e9, -1e9, 1e9, -1e9, 1e9)], 3, 3)
    solid = subgrid.solid_mask((13, 3, 3), 1, boxes, "linear")
    fl = Fluid(solid.shape, 1.0, collision="bgk", body_force=G, solid=solid,
               wall_fractions=subgrid.wall_link_fractions(solid, 1, boxes), wall_scheme="linear")
    fl.step(int(12 * W * W))
    _, u = fl.fields()
    fluid = solid[:, 0, 0] == 0
    x = (np.arange(13) + 0.5 - 1)[fluid]
    ua = G / (2 * NU) * x * (W - x)
    assert u[2, :, 1, 1][fluid].sum() / ua.sum() - 1.0 > 0.01


def test_subgrid_walls_conserve_mass():
    """Total mass over a transient from rest and then in the steady state (relative drift)."""
    solid, wf = _plates(10.8)
    fl, m0 = _steady(solid, wf, 400)
    m1 = fl.total_mass()
    fl.step(400)
    assert abs(m1 / m0 - 1.0) < 1e-6
    assert abs(fl.total_mass() / m1 - 1.0) < 1e-9


def test_ridged_cell_aperture_is_w_minus_a_at_screening_resolution():
    """Ridges along the whole length: the flow sees plates at the ridge tops, a distance w − a
    apart; at d/δx 6 (w/d 1.8, a/d 0.1) bounce-back realises 9 δx, sub-grid walls 10.2 δx."""
    N, w_d, a_d = 6, 1.8, 0.1
    cell = make_cell(w_d=w_d, a_d=a_d, n_ridges=1, ridge_length_d=0.5, h_d=0.5, l_d=0.5,
                     resolution=N, walls="subgrid")
    assert cell.w_d_effective == pytest.approx(w_d) and cell.a_d_effective == pytest.approx(a_d)
    bb = make_cell(w_d=w_d, a_d=a_d, n_ridges=1, ridge_length_d=0.5, h_d=0.5, l_d=0.5,
                   resolution=N)
    assert bb.w_lu - bb.a_lu == 10 or bb.w_lu - bb.a_lu == 9     # snapped to whole nodes
    fl, _ = _steady(cell.solid, cell.wall_fractions(), int(12 * 10.2 ** 2))
    _, u = fl.fields()
    fluid = cell.solid[:, 1, 1] == 0
    x = (np.arange(cell.nx) + 0.5 - 1)[fluid]
    roots = np.sort(np.roots(np.polyfit(x, u[2, :, 1, 1][fluid], 2)).real)
    assert abs((roots[1] - roots[0]) - (w_d - a_d) * N) < 0.05
    assert roots[0] == pytest.approx(a_d * N, abs=0.05)


def test_scene_subgrid_realises_w_and_a_exactly_and_paper_refuses_it():
    from solver.trial.scene import Scene
    s = Scene(resolution=6, fidelity="screening", walls="subgrid")
    assert s.derived["w_d_effective"] == pytest.approx(1.8)
    assert s.derived["a_d_effective"] == pytest.approx(0.1)
    assert Scene(resolution=6, fidelity="screening").derived["a_d_effective"] == pytest.approx(1 / 6)
    with pytest.raises(ParameterError, match="walls"):
        Scene(walls="subgrid")
    with pytest.raises(ParameterError, match="walls"):
        Scene(resolution=6, walls="bouzidi")
    with pytest.raises(ParameterError, match="walls"):
        Scene(resolution=6, collision="trt", tau=0.8, walls="subgrid")


@pytest.mark.slow
@pytest.mark.parametrize("W", [7.3, 10.2, 10.8, 13.5, 20.6])
def test_poiseuille_sub_grid_walls_long_horizon(W):
    prof, flow, width, dm = _profile_errors(W, steps_factor=60.0)
    assert prof < 1e-4 and abs(flow) < 1e-4 and abs(width - W) < 0.01 and abs(dm) < 1e-5


_CAMPAIGN = """name: sg
seed: 1
trials: 1
scene:
{scene}grid:
  phi: 0.2
"""


def _plan(tmp_path, scene):
    from click.testing import CliRunner
    from clogcampaign.cli import main
    f = tmp_path / "c.yaml"
    f.write_text(_CAMPAIGN.format(scene=scene))
    return CliRunner().invoke(main, ["plan", str(f)])


def test_subgrid_walls_under_the_paper_tier_are_refused_in_one_line(tmp_path):
    r = _plan(tmp_path, "  walls: subgrid\n")
    assert r.exit_code == 2
    msg = r.output.strip()
    assert "\n" not in msg and "scene.walls" in msg and "bounce_back" in msg, msg
    assert not (tmp_path / "runs").exists()
    r = _plan(tmp_path, "  fidelity: screening\n  walls: bouzidi\n")
    assert r.exit_code == 2 and "scene.walls" in r.output and "subgrid" in r.output, r.output


def test_screening_plan_with_subgrid_walls_reports_exact_w_and_a(tmp_path):
    r = _plan(tmp_path, "  fidelity: screening\n  walls: subgrid\n")
    assert r.exit_code == 0, r.output
    assert "0.1667" not in r.output and "1.833" not in r.output, r.output


def test_subgrid_trial_runs_on_a_small_box():
    """A coupled trial with sub-grid walls (d/δx 6 small cell, the golden scene's physics, D̄ 3)
    runs to its stop, conserves the fluid's mass to round-off and records the option."""
    from solver.trial.run import Scene, Trial
    sc = Scene(w_d=1.8, phi=0.3, St=0.3, Ad_w=4.0, Ad_p=1.0, resolution=6, h_d=3.0, l_d=6.0,
               ridge_count=1, stop_D=3.0, walls="subgrid", fidelity="screening")
    tr = Trial(sc, 7)
    m0 = tr.system.fluid.total_mass()
    res = tr.run()
    assert res.status == "done", res.failure_reason
    assert res.provenance["walls"] == "subgrid" and res.n_injected > 0
    assert tr.cell.upper_plane_x == pytest.approx(1.9 * 6)
    assert abs(tr.system.fluid.total_mass() / m0 - 1.0) < 1e-9


def test_links_a_particle_covers_keep_halfway_bounce_back():
    """InterpolatedWalls.apply with ``covered`` (the PSM weight B per node): a link whose fluid
    node or upstream node has B > 0 keeps the bounced population and its node's rest population;
    every other link gets exactly what apply without ``covered`` gives it."""
    W = 10.8
    boxes = subgrid.periodic_boxes([(-1e9, 0.0, -1e9, 1e9, -1e9, 1e9),
                                    (W, 1e9, -1e9, 1e9, -1e9, 1e9)], 4, 4)
    solid = subgrid.solid_mask((13, 4, 4), 1, boxes, "linear")
    fl = Fluid(solid.shape, 1.0, collision="bgk", solid=solid, wall_scheme="linear",
               wall_fractions=subgrid.wall_link_fractions(solid, 1, boxes))
    iw = fl.subgrid
    rng = np.random.default_rng(3)
    buf0 = rng.random(fl._buf.shape)
    covered = np.zeros(solid.size)
    covered[iw.rest[0]] = 0.4                      # one link's node
    covered[iw.upstream[-1]] = 1.0                 # and another's upstream node
    hit = (covered[iw.rest] > 0) | (covered[iw.upstream] > 0)
    assert hit.any() and (~hit).any()
    for parity in (0, 1):
        plain, masked = buf0.copy(), buf0.copy()
        iw.apply(plain, parity)
        iw.apply(masked, parity, covered)
        s0 = iw.slots[parity][0]
        assert np.array_equal(masked[s0[hit]], buf0[s0[hit]])
        assert np.array_equal(masked[s0[~hit]], plain[s0[~hit]])
        untouched = np.setdiff1d(iw.rest[hit], iw.rest[~hit])      # rest slots of covered nodes only
        assert np.array_equal(masked[untouched], buf0[untouched])


def test_linear_mask_cell_keeps_a_solid_top_layer_when_the_plane_is_past_a_half_node():
    """With the linear scheme's mask (node centres inside the solid) the top recessed plane at
    w + a = 20.9 δx (d/δx 11) still has a solid node layer above the last fluid one."""
    cell = make_cell(w_d=1.8, a_d=0.1, resolution=11, h_d=3.0, l_d=6.0, n_ridges=1,
                     walls="subgrid", wall_scheme="linear")
    assert cell.upper_plane_x == pytest.approx(20.9)
    top = cell.solid[-1]
    assert top.all()
    x = np.arange(cell.nx) + 0.5 - cell.origin_x
    assert np.all(cell.solid[x > 20.9].astype(bool)) and not cell.solid[(x > 1) & (x < 19)].any()


@pytest.mark.slow
def test_reference_scene_subgrid_trial_stays_healthy_past_the_old_blow_up():
    """The first coupled trial with sub-grid walls at the reference case (screening numerics,
    pressure-gradient force off, trial 0 of campaigns/reference-case/ablation-no-pressure-force.yaml)
    failed at D̄ 23 on the fluid Mach check with the parabolic scheme. With the trials' scheme
    (linear Bouzidi, halfway bounce-back on covered links) it runs to D̄ 30 without a failed
    health check (the local density bar |ρ − 1| ≤ 0.5 included)."""
    import dataclasses
    from pathlib import Path
    from clogcampaign.expand import trials
    from clogcampaign.spec import load_campaign
    from solver.trial.run import Scene, Trial
    spec, _ = load_campaign(Path(__file__).resolve().parents[1] / "campaigns" / "reference-case"
                            / "ablation-no-pressure-force.yaml")
    t0 = trials(spec)[0]
    sc = dataclasses.replace(Scene.from_campaign(t0.point.params, spec.scene), stop_D=30.0)
    res = Trial(sc, t0.seed).run()
    assert res.status == "done", res.failure_reason
