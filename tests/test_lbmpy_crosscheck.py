"""lbmpy's PSM against ours (solver/verification/lbmpy_psm.py): the same sphere array, ε field,
B2 weighting, NEBB solid operator, BGK τ = 1; K within 1 %. Runs only where lbmpy is installed
(the bench extra); its kernel generation takes minutes, so the comparison is slow."""
import math

import pytest

from solver.verification import lbmpy_psm as L


def test_without_lbmpy_the_case_reports_itself_skipped(monkeypatch):
    monkeypatch.setattr(L, "lbmpy_available", lambda: "lbmpy not installed (test)")
    (r,) = L.crosscheck()
    assert r.report_only and math.isnan(r.value) and r.note.startswith("skipped: lbmpy not installed")


@pytest.mark.slow
def test_lbmpy_psm_matches_ours_within_1_percent():
    pytest.importorskip("lbmpy", reason="lbmpy is in the bench extra (pip install '.[bench]')")
    recs = L.crosscheck((0.027, 0.125), 10)
    for r in recs:
        assert abs(r.value) <= L.CROSSCHECK_TOL == 0.01, (r.name, r.details)
