"""What the speed-vs-error page says of its Poiseuille case: each record's error against the
method's exact discrete error (8Λ − 1)/w² (:func:`solver.verification.lbm.poiseuille_flux_error`),
and, for a configuration held to a bar, the Λ that would meet it at its width. Every sentence is
generated from the records (``details.width``, collision, τ)."""
from __future__ import annotations

from solver.lbm.lattice import magic_parameter
from solver.verification.lbm import poiseuille_flux_error


def exact_error(r: dict) -> float | None:
    """The exact discrete error of one Poiseuille record, or None without its width."""
    w = (r.get("details") or {}).get("width")
    if w is None:
        return None
    return poiseuille_flux_error(int(w), magic_parameter(r["collision"], float(r["tau"])))


def agreement_lines(records) -> list[str]:
    """One line per precision: the largest |measured − exact| over the grid's Poiseuille records."""
    out = []
    for prec in ("f64", "f32"):
        d = [abs(r["error"] - e) for r in records
             if r["case"] == "poiseuille" and r["precision"] == prec and r.get("error") is not None
             and (e := exact_error(r)) is not None]
        if d:
            out.append(f"- poiseuille, {prec}: every error is the method's exact discrete one, "
                       f"(8Λ − 1)/w² (w the channel's width in nodes, Λ = (τ⁺ − ½)(τ⁻ − ½), BGK "
                       f"(τ − ½)²), within {max(d):.1g} over {len(d)} configurations. The case "
                       "measures the width in nodes and Λ alone: 1/w² at BGK τ 1, 1/(2w²) at TRT "
                       "Λ 3/16 (the node values exact, their mean over the nodes 1/(2w²) above the "
                       "continuous mean), 0 at Λ 1/8 (the wall slip cancels that).")
    return out


def bar_reason(r: dict, budget: float) -> str:
    """Why a configuration's Poiseuille error is what it is against ``budget`` (the paper tier's),
    and the Λ range that would meet it at this width."""
    w = (r.get("details") or {}).get("width")
    e = exact_error(r)
    if e is None:
        return ""
    lam = magic_parameter(r["collision"], float(r["tau"]))
    lo, hi = (1 - budget * w * w) / 8, (1 + budget * w * w) / 8
    return (f"; exactly (8Λ − 1)/w² = {e:+.3g} at w = {w} nodes, Λ = {lam:.4g}: at this width "
            f"|error| ≤ {budget:.3g} needs Λ in [{max(lo, 0):.3g}, {hi:.3g}]")
