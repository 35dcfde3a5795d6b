"""analysis.poiseuille_note: the speed-vs-error page's reading of its Poiseuille case against the
method's exact discrete error (8Λ − 1)/w² (solver.verification.lbm.poiseuille_flux_error; that the
LBM gives it is tests/test_lbm_verification.py), from records alone."""
import pytest

from analysis import poiseuille_note as pn
from solver.lbm.lattice import magic_parameter
from solver.verification.lbm import poiseuille_flux_error


def _rec(w, collision, tau, err, precision="f64"):
    return {"case": "poiseuille", "resolution": 6, "collision": collision, "tau": tau,
            "precision": precision, "error": err, "details": {"width": w}}


def test_exact_error_values():
    assert poiseuille_flux_error(11, magic_parameter("bgk", 1.0)) == pytest.approx(1 / 121)
    assert poiseuille_flux_error(11, magic_parameter("trt", 0.8)) == pytest.approx(0.5 / 121)
    assert poiseuille_flux_error(18, 1 / 8) == 0.0
    with pytest.raises(ValueError, match="collision"):
        magic_parameter("mrt", 1.0)
    assert pn.exact_error({"case": "poiseuille", "collision": "bgk", "tau": 1.0}) is None


def test_agreement_line_reports_the_largest_deviation_per_precision():
    recs = [_rec(11, "bgk", 1.0, 1 / 121 + 2e-12), _rec(18, "trt", 1.5, 0.5 / 324 - 1e-12),
            _rec(11, "bgk", 1.0, 1 / 121 + 7e-6, "f32"),
            {"case": "sphere_drag", "collision": "bgk", "tau": 1.0, "precision": "f64", "error": 0.3}]
    lines = pn.agreement_lines(recs)
    assert len(lines) == 2
    assert "f64" in lines[0] and "within 2e-12 over 2 configurations" in lines[0]
    assert "f32" in lines[1] and "within 7e-06 over 1 configurations" in lines[1]


def test_bar_reason_gives_the_lambda_range_at_the_width():
    # w 11, budget 1/324: |8Λ − 1| ≤ 121/324 → Λ in [(1 − 0.3735)/8, (1 + 0.3735)/8]
    s = pn.bar_reason(_rec(11, "trt", 0.8, 0.5 / 121), 1 / 324)
    assert "= +0.00413 at w = 11 nodes, Λ = 0.1875" in s
    assert "Λ in [0.0783, 0.172]" in s
    assert pn.bar_reason({"collision": "bgk", "tau": 1.0}, 0.003) == ""
