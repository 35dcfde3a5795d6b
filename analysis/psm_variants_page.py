"""The speed-vs-error page's section on the PSM weighting and solid-operator variants: the
sphere-array drag error of each variant (records of :func:`solver.verification.psm_variants.run_variants`)
per d/δx and solid fraction, the worst |error| per resolution, and which variant does best
(every sentence generated from the numbers)."""
from __future__ import annotations

from solver.verification.psm_variants import summary

LABEL = {("B2", "nebb"): "B2 + NEBB (paper)", ("B1", "nebb"): "B1 + NEBB",
         ("B2", "sc3"): "B2 + SC3", ("B1", "sc3"): "B1 + SC3"}


def _label(w, o):
    return LABEL.get((w, o), f"{w} + {o.upper()}")


def _trend(per: dict) -> str:
    """'falls' / 'grows' / 'not monotone' of the worst |error| with d/δx."""
    vals = [per[d] for d in sorted(per)]
    if all(b < a for a, b in zip(vals, vals[1:])):
        return "falls with d/δx"
    if all(b > a for a, b in zip(vals, vals[1:])):
        return "grows with d/δx"
    return "is not monotone in d/δx"


def section(records: list[dict], command: str, trials=None) -> list[str]:
    """Markdown lines of the section (empty without records); ``trials``: records of
    :func:`solver.verification.psm_variants.run_trials`."""
    if not records:
        return []
    res = sorted({r["resolution"] for r in records})
    cs = sorted({r["c"] for r in records})
    head = ["variant", "d/δx"] + [f"c = {c:g}" for c in cs] + ["worst \\|error\\|"]
    rows = []
    for s in summary(records):
        w, o = s["weighting"], s["solid_operator"]
        for d in res:
            got = {r["c"]: r["error"] for r in records
                   if (r["weighting"], r["solid_operator"], r["resolution"]) == (w, o, d)}
            if not got:
                continue
            rows.append([_label(w, o), str(d)] + [f"{got[c]:+.3f}" if c in got else "—" for c in cs]
                        + [f"{s['max_abs_error_by_resolution'][d]:.3f}"])
    L = ["", "## PSM weighting and solid operator (sphere-array drag)", "",
         f"*Rows of `{command}`.* Zick & Homsy simple cubic array, error K/K_ZH − 1, full size, "
         "linear ε, BGK τ 1, f64, steady to 1e-7 per 100 steps. Weightings: B2 = ε(τ − ½)/((1 − ε) "
         "+ (τ − ½)) (Noble & Torczynski 1998, the paper's) and B1 = ε. Solid operators: NEBB "
         "(Noble & Torczynski 1998, the paper's) and SC3 (Owen et al. 2011: the solid velocity in "
         "both equilibria, Ω^s_i = [f_ī − f^eq_ī(ρ, u_s)] − [f_i − f^eq_i(ρ, u_s)]). Set with "
         "`scene.psm_weighting` and `scene.solid_operator` under `fidelity: custom`; the named "
         "tiers keep B2 + NEBB. Ordered by the worst |error| over every d/δx and c.", ""]
    L.append("| " + " | ".join(head) + " |")
    L.append("|" + "|".join("---" for _ in head) + "|")
    L += ["| " + " | ".join(r) + " |" for r in rows]
    L += [""]
    summ = summary(records)
    for s in summ:
        per = s["max_abs_error_by_resolution"]
        signs = {(r["error"] > 0) for r in records
                 if (r["weighting"], r["solid_operator"]) == (s["weighting"], s["solid_operator"])}
        sign = "too high" if signs == {True} else "too low" if signs == {False} else "of both signs"
        L.append(f"- {_label(s['weighting'], s['solid_operator'])}: worst |error| "
                 + ", ".join(f"{per[d]:.3f} at d/δx {d}" for d in sorted(per))
                 + f"; it {_trend(per)}; the drag is {sign}.")
    best = summ[0]
    conv = [s for s in summ if _trend(s["max_abs_error_by_resolution"]) == "falls with d/δx"]
    L += ["", f"Smallest worst |error| over the whole table: "
              f"{_label(best['weighting'], best['solid_operator'])} ({best['max_abs_error']:.3f}).",
          ]
    if conv:
        c0 = min(conv, key=lambda s: (s["max_abs_error"], s["mean_abs_error"]))
        L.append(f"Smallest worst |error| among the variants whose error falls with d/δx: "
                 f"{_label(c0['weighting'], c0['solid_operator'])} ({c0['max_abs_error']:.3f}).")
    finest = max(res)
    fb = min(summ, key=lambda s: s["max_abs_error_by_resolution"].get(finest, float("inf")))
    L.append(f"Smallest worst |error| at d/δx {finest}: {_label(fb['weighting'], fb['solid_operator'])} "
             f"({fb['max_abs_error_by_resolution'][finest]:.3f}).")
    if trials:
        from solver.verification.psm_variants import TRIAL_SCENE
        scene = ", ".join(f"{k} {v:g}" for k, v in TRIAL_SCENE.items())
        L += ["", f"Small-box coupled trial ({scene}; freely moving particles):", ""]
        for t in trials:
            how = (f"ran to its end ({t['steps']} steps, {t['n_injected']} particles)"
                   if t["status"] == "done" else
                   f"{t['status']} after {t['steps']} steps: {t['failure_reason']}")
            L.append(f"- {_label(t['weighting'], t['solid_operator'])}: {how}.")
    return L
