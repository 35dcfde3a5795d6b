"""Fluid mass inside a fixed PSM sphere (solver/verification/psm_interior.py): the NEBB solid
operator moves it in at a steady rate, without bound; superposition and SC3 keep it steady. Each
test states its tolerance; the full-length case with lbmpy beside it is `clog verify`'s."""
import pytest

from solver.verification import psm_interior as P

pytestmark = pytest.mark.usefixtures("one_numba_thread")

STEPS = 4000        # c 0.125, d/δx 10, G 3e-5; the window is steps 2 000–4 000


@pytest.fixture(scope="module")
def nebb():
    return P.interior_mass_rate("nebb", steps=STEPS)


def _steady(r, tol=0.05):
    return abs(r["slope_interior_second"] / r["slope_interior_first"] - 1) <= tol


def test_nebb_moves_mass_into_the_interior_at_a_steady_rate(nebb):
    """The interior's mean density rises and the free fluid's falls; the rate over steps
    3 000–4 000 equals that over 2 000–3 000 within 5 % (a linear drift: neither a transient that
    settles nor a runaway); over the window the interior gains more than 10× the bounded bar."""
    assert nebb["slope_interior"] > 0 > nebb["slope_free"], nebb
    assert _steady(nebb), nebb
    assert nebb["rho_interior_end"] > 1 > nebb["rho_free_end"]
    assert nebb["delta_interior"] > 10 * P.BOUNDED_TOL


@pytest.mark.parametrize("op", ["superposition", "sc3"])
def test_superposition_and_sc3_keep_the_interior_density_steady(op):
    """|Δ⟨ρ⟩_interior| over steps 2 000–4 000 ≤ 1e-6 (NEBB's is about 6e-5 there)."""
    r = P.interior_mass_rate(op, steps=STEPS)
    assert abs(r["delta_interior"]) <= P.BOUNDED_TOL, r


def test_an_interior_density_excess_does_not_change_the_flow():
    """design §8 item 13, the reason the trials' density bound leaves B = 1 nodes out: the
    interior of the steady-flow sphere raised to ρ 1.8 gives off part of it (to between 1.2 and
    1.6; measured 1.364), then stays within 1e-4 of where it settled over the last 2 000 steps
    (the method's own drift is 2e-8 per step, 4e-5 there); the mass flux through the array (the
    drag coefficient at the fixed force) differs from the unkicked copy's by ≤ PASSIVE_TOL
    (1e-4, measured 9e-7) once the kick's transient (≤ 5 %, measured 1.4 %) has passed."""
    r = P.interior_excess_response()
    assert abs(r["rho_interior_kicked"] - 1.8) < 0.01, r
    assert 1.2 < r["rho_interior_end"] < 1.6 and abs(r["rho_interior_drift_last_half"]) < 1e-4, r
    assert abs(r["flux_rel_change"]) <= P.PASSIVE_TOL < r["flux_transient_max"] <= 0.05, r


def test_an_interior_excess_drags_the_fluid_along_with_a_moving_particle():
    """design §8 item 13, the limit of the above: the same sphere with u_s = ±1e-3 ẑ in fluid
    started at that velocity. Without an excess the relative flow is the same for +U and -U
    (Galilean, |asymmetry| ≤ 1e-3; measured 2.5e-4); with the interior kicked to 1.8 (settled
    excess 0.32 over the surrounding fluid) it is not (measured 9.3 %, bar > 5 %), a slip of
    0.64 · U per unit excess (pinned to 0.3-1.0): the method's error for a particle that moves
    with an interior excess, reported, not bounded."""
    r = P.interior_excess_moving()
    assert abs(r["asymmetry_plain"]) <= 1e-3, r
    assert r["asymmetry_excess"] > 0.05 and 0.3 < r["slip_coefficient"] < 1.0, r


def test_lbmpy_nebb_also_moves_mass_into_the_interior(nebb):
    """lbmpy's NEBB PSM on the same box (skipped without lbmpy): its interior density rises too,
    at a steady rate (within 5 %), so the drift belongs to the method, not to this implementation;
    this code's rate is the larger (the codes differ in how the body force enters the partly
    covered nodes)."""
    pytest.importorskip("lbmpy")
    theirs = P.lbmpy_interior_mass_rate(steps=STEPS)
    assert theirs["slope_interior"] > 0 and _steady(theirs), theirs
    assert nebb["slope_interior"] > theirs["slope_interior"]


def test_the_figure_draws_each_operator_and_lbmpy_from_the_records(tmp_path, nebb):
    """analysis.verification_plots.plot_psm_interior works from the records' details alone: one
    PNG with the NEBB series (and lbmpy's when the record carries it); no records, no figure."""
    from analysis.verification_plots import plot_psm_interior
    recs = [{"name": "psm_interior_mass_nebb", "details": {**nebb, "G": P.G_INTERIOR,
                                                          "lbmpy": dict(nebb)}},
            {"name": "psm_interior_mass_sc3", "details": {**nebb, "G": P.G_INTERIOR}}]
    assert len(nebb["series_step"]) == len(nebb["series_rho_interior"]) == 17
    (path,) = plot_psm_interior(recs, tmp_path)
    assert path.endswith("psm_interior_mass.png") and (tmp_path / "psm_interior_mass.png").stat().st_size > 0
    assert plot_psm_interior([], tmp_path / "none") == []
