"""`clog bench trial`: the quick mode runs and its rows have the documented schema (no timing
assertions: the numbers depend on the machine and its load). The quick run takes ≈ 75 s at one
thread (≈ 2 min at two on the loaded machine), so it is ``slow``; the row builders are checked fast."""
import json
import math

import pytest

from solver.coupling import bench
from solver.lbm.fluid import PSM_MERGE_GAP

SWITCHES = {"no_dlvo", "minimal_n_sub", "early_stop_on_clog", "no_wall_work", "psm_merge_gap",
            "particle_work_2N",
            "particle_work_2x_domain", "dlvo_pairs_within_cutoff"}


@pytest.fixture(scope="module")
def rows():
    return bench.run_benchmark(quick=True)


def test_switch_row_and_best_of_rounds():
    """ratio = without/with; the alternating rounds keep the smallest time of each side."""
    r = bench._switch("x", 2.0, 5.0, "part", 10.0, "how", n_sub=3)
    assert r["kind"] == "switch" and r["ratio"] == 2.5 and r["n_sub"] == 3
    a = iter([3.0, 1.0, 2.0])
    b = iter([6.0, 4.0, 5.0])
    assert bench._alternate(lambda: next(a), lambda: next(b)) == (1.0, 4.0)


@pytest.mark.slow
def test_quick_rows_schema(rows):
    kinds = [r["kind"] for r in rows]
    assert kinds.count("breakdown") == 3 and kinds.count("bare_lbm") == 1
    assert kinds.count("projection") == 1
    json.dumps(rows)                                   # --json writes them
    for r in rows:
        if r["kind"] == "breakdown":
            assert r["n_particles"] > 0 and r["coupled_ms"] > 0
            assert {"lbm", "mapping", "dem", "dlvo", "n_sub"} <= set(r)
    sw = {r["name"]: r for r in rows if r["kind"] == "switch"}
    assert set(sw) == SWITCHES
    for r in sw.values():
        assert r["with_ms"] > 0 and r["without_ms"] > 0
        assert r["ratio"] == pytest.approx(r["without_ms"] / r["with_ms"], rel=1e-12)
        assert r["part"] and r["how"] and r["quick"] is True and math.isfinite(r["coupled_ms"])


@pytest.mark.slow
def test_switch_rows_describe_their_states(rows):
    sw = {r["name"]: r for r in rows if r["kind"] == "switch"}
    e = sw["early_stop_on_clog"]
    # the reduced trial below one particle's aperture clogs, and the projection runs to D̄ = 200
    assert e["clogged"] is True and e["projected"] is True
    assert e["steps_without"] > e["steps_with"] > 0
    assert e["without_to_step_limit_ms"] > e["without_ms"]
    w = sw["no_wall_work"]
    assert 0.0 < w["wall_fraction"] < 1.0 and isinstance(w["kernel_switch"], bool)
    p2, pd = sw["particle_work_2N"], sw["particle_work_2x_domain"]
    assert p2["n_without"] > 1.5 * p2["n_with"] > 0
    assert pd["n_with"] == p2["n_with"] and 0.5 * pd["n_with"] < pd["n_without"] < 1.5 * pd["n_with"]
    assert p2["expected_ratio"] == pytest.approx(p2["n_without"] / p2["n_with"])
    f = sw["dlvo_pairs_within_cutoff"]
    assert f["pairs_cutoff"] >= f["pairs_contact"] >= 0
    assert sw["minimal_n_sub"]["n_sub"] < sw["minimal_n_sub"]["n_sub_fixed"]


@pytest.mark.slow
def test_merge_gap_switch_times_the_default_gap_against_none(rows):
    sw = {r["name"]: r for r in rows if r["kind"] == "switch"}["psm_merge_gap"]
    assert sw["gap"] == PSM_MERGE_GAP and sw["with_ms"] > 0 and sw["without_ms"] > 0
