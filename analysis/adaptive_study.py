"""Adaptive φ̄ sampling against the paper's grid on the synthetic-logistic model: the page
docs/adaptive-sampling.md and its figure.

For each shape (a known logistic truth), ``n_rep`` simulated campaigns of one combination are run
in-process with Bernoulli draws (:mod:`analysis.adaptive_sim`): the paper's grid (10 trials per φ̄,
equally spaced between the largest φ̄ with P ≤ 0.01 and the smallest with P ≥ 0.99) and the
adaptive design (:mod:`analysis.design`, rounds of ``batch``, starting from nothing over the
allowed φ̄ 0.01–0.36 in steps of 0.01), the adaptive one fitted after every round. Each fit is the
one ``clog analyze`` makes (MLE, Firth under separation, BCa bootstrap; ``n_boot`` resamples).

Usage: ``python -m analysis.adaptive_study --doc docs/adaptive-sampling.md`` (``make adaptive-page``).
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from .adaptive_sim import adaptive_run, ci_record, paper_grid, prob, summarise, truth_quantiles
from .design import allowed_values

COMMAND = "python -m analysis.adaptive_study --doc docs/adaptive-sampling.md"

#: (name, φ̄5, φ̄95): the paper's reference shape, a steep and a shallow one.
SHAPES = (("reference", 0.05, 0.20), ("steep", 0.10, 0.15), ("shallow", 0.03, 0.30))


def shape_params(phi5: float, phi95: float) -> tuple[float, float]:
    """(φ̄50, s) of the logistic with these φ̄5 and φ̄95."""
    return (phi5 + phi95) / 2, (phi95 - phi5) / (2 * np.log(19.0))


def run_shape(phi5, phi95, n_rep, n_boot, batch, seed, allowed, trials_per_phi=10,
              grid_points=10, reach=1.5) -> dict:
    phi50, s = shape_params(phi5, phi95)
    truth = truth_quantiles(phi50, s)
    grid = paper_grid(phi50, s, allowed, grid_points)
    n_grid = grid.size * trials_per_phi
    n_max = int(np.ceil(reach * n_grid / batch) * batch)
    checks = list(range(2 * batch, n_max + 1, batch))
    # the adaptive design as a user would start it (the whole allowed range), and told the same
    # bracket as the grid (its φ̄ limited to the grid's range): the share due to prior knowledge
    ranges = {"adaptive": np.asarray(allowed),
              "bracketed": np.asarray(allowed)[(allowed >= grid.min() - 1e-12)
                                               & (allowed <= grid.max() + 1e-12)]}
    g = []
    a = {k: {n: [] for n in checks} for k in ranges}
    for r in range(n_rep):
        rng = np.random.default_rng([seed, r])
        gx = np.repeat(grid, trials_per_phi)
        gy = rng.random(gx.size) < prob(gx, phi50, s)
        g.append(ci_record(gx, gy, truth, n_boot, np.random.default_rng([seed, r, 1])))
        for v, (k, allow) in enumerate(ranges.items()):
            _, _, snaps = adaptive_run(phi50, s, allow, n_max, batch,
                                       np.random.default_rng([seed, r, 3, v]),
                                       checkpoints=set(checks))
            for n, (x, y) in snaps.items():
                a[k][n].append(ci_record(x, y, truth, n_boot,
                                         np.random.default_rng([seed, r, 2, v, n])))
    out = {"phi5": phi5, "phi95": phi95, "phi50": phi50, "s": s, "grid_phis": grid.tolist(),
           "n_grid": n_grid, "grid": summarise(g), "checks": checks}
    for k in ranges:
        out[k] = {n: summarise(a[k][n]) for n in checks}
    return out


def reached(res: dict, key: str, variant: str = "adaptive") -> int | None:
    """Smallest adaptive trial count whose median width is ≤ the grid's (None: not reached)."""
    target = res["grid"][key]
    return next((n for n in res["checks"] if res[variant][n][key] <= target), None)


def _at(res: dict, n: int, variant: str = "adaptive") -> dict:
    """Adaptive summary at trial count ``n`` (the nearest checkpoint not above it)."""
    ok = [c for c in res["checks"] if c <= n]
    return res[variant][ok[-1]] if ok else res[variant][res["checks"][0]]


def plot(results: dict, png: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(results), figsize=(4.2 * len(results), 3.6), sharey=False)
    for ax, (name, res) in zip(np.atleast_1d(axes), results.items()):
        n = res["checks"]
        for key, style, label in (("phi5_width", "-", "φ̄5"), ("phi95_width", "--", "φ̄95")):
            ax.plot(n, [res["adaptive"][c][key] for c in n], style, color="C0",
                    label=f"adaptive {label}")
            ax.plot(n, [res["bracketed"][c][key] for c in n], style, color="C2", lw=1,
                    label=f"adaptive in the grid's bracket {label}")
            ax.plot([res["n_grid"]], [res["grid"][key]], "o" if key == "phi5_width" else "s",
                    color="C3", label=f"grid {label}")
            ax.axhline(res["grid"][key], color="C3", ls=":", lw=0.8)
        ax.axvline(res["n_grid"] / 2, color="0.5", lw=0.8)
        ax.text(res["n_grid"] / 2, ax.get_ylim()[1], " 50 % of grid", va="top", fontsize=8,
                color="0.4")
        ax.set_title(f"{name}: φ̄5 {res['phi5']:g}, φ̄95 {res['phi95']:g}")
        ax.set_xlabel("trials")
        ax.set_ylabel("median 95 % CI width")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def _pct(v: float) -> str:
    return f"{100 * v:.1f} %"


def render(results: dict, png_rel: str, meta: dict) -> str:
    L = ["# Adaptive φ̄ sampling against the paper's grid (synthetic-logistic model)", "",
         f"Generated by `{COMMAND}` (`make adaptive-page`); do not edit by hand. "
         f"{meta['n_rep']} simulated campaigns per shape, {meta['n_boot']} bootstrap resamples per "
         f"fit (BCa), adaptive rounds of {meta['batch']} trials, seed {meta['seed']}; "
         f"{meta['seconds']:.0f} s on one core.", "",
         "**Synthetic**: the truth is P = 1/(1 + exp(−(φ̄ − φ̄50)/s)); no simulation was run. "
         "Each campaign is one combination of the other axes.", "",
         "- **Grid** — the paper's rule: 10 trials at each of 10 φ̄ (fewer where they coincide "
         "on the 0.01 steps) equally spaced between the largest φ̄ with P ≤ 0.01 and the smallest "
         "with P ≥ 0.99 of the true curve (within 0.01–0.36). It is told where the transition "
         "lies, as the paper's pilot runs tell it.",
         "- **Adaptive** — `sampling: {mode: adaptive}` (`analysis.design`): it starts from "
         "nothing, spreading its first round over 0.01–0.36 in steps of 0.01, brackets under "
         "separation, then chooses each round greedily to reduce Var(φ̄5) + Var(φ̄95) of the "
         "fitted model (a locally c-optimal design). It is fitted after every round.",
         "- Both are fitted as `clog analyze` fits (MLE, Firth under separation, BCa bootstrap). "
         "Widths are of the 95 % CIs clipped to 0–0.36; coverage is the share of CIs holding "
         "the true value.", "",
         f"![median CI width against trials]({png_rel})", "",
         "## Equal trial counts", "",
         "| shape | φ̄5 / φ̄95 true | trials | grid φ̄5 width | adaptive φ̄5 width | grid φ̄95 "
         "width | adaptive φ̄95 width | coverage φ̄5 grid / adaptive | coverage φ̄95 grid / adaptive |",
         "|---|---|---|---|---|---|---|---|---|"]
    for name, r in results.items():
        for n in (r["n_grid"] // 2, r["n_grid"]):
            a, g = _at(r, n), r["grid"]
            L.append(f"| {name} | {r['phi5']:g} / {r['phi95']:g} | {n} | "
                     f"{g['phi5_width']:.3f}{'' if n == r['n_grid'] else ' (at ' + str(r['n_grid']) + ')'} | "
                     f"{a['phi5_width']:.3f} | {g['phi95_width']:.3f} | {a['phi95_width']:.3f} | "
                     f"{_pct(g['phi5_coverage'])} / {_pct(a['phi5_coverage'])} | "
                     f"{_pct(g['phi95_coverage'])} / {_pct(a['phi95_coverage'])} |")
    L += ["", "The grid's widths are those of its full campaign; the rows at half its trials show "
          "what adaptive sampling reaches with 50 % of them.", "",
          "## Trials at which adaptive sampling reaches the grid's width", "",
          "| shape | grid trials | adaptive trials for φ̄5 | for φ̄95 | for both | share of the "
          "grid's trials | target (≤ 50 %) | coverage at that count φ̄5 / φ̄95 |",
          "|---|---|---|---|---|---|---|---|"]
    verdicts = []
    for name, r in results.items():
        n5, n95 = reached(r, "phi5_width"), reached(r, "phi95_width")
        both = max(n5, n95) if n5 is not None and n95 is not None else None
        share = both / r["n_grid"] if both else None
        met = share is not None and share <= 0.5
        cov = _at(r, both) if both else None
        verdicts.append((name, met, share))
        nmax = r["checks"][-1]
        share_txt = _pct(share) if share else "> " + _pct(nmax / r["n_grid"])
        L.append(f"| {name} | {r['n_grid']} | {n5 if n5 else f'> {nmax}'} | "
                 f"{n95 if n95 else f'> {nmax}'} | {both if both else f'> {nmax}'} | "
                 f"{share_txt} | "
                 f"{'met' if met else 'not met'} | "
                 + (f"{_pct(cov['phi5_coverage'])} / {_pct(cov['phi95_coverage'])}" if cov else "—")
                 + " |")
    L += ["", "## Adaptive sampling told the grid's bracket", "",
          "The same design with its φ̄ limited to the grid's range (the knowledge the grid is "
          "given), to separate what the design saves from what prior knowledge saves.", "",
          "| shape | grid trials | trials for both widths | share | φ̄5 / φ̄95 width at 50 % of the "
          "grid's trials | coverage there φ̄5 / φ̄95 |", "|---|---|---|---|---|---|"]
    for name, r in results.items():
        n5, n95 = reached(r, "phi5_width", "bracketed"), reached(r, "phi95_width", "bracketed")
        both = max(n5, n95) if n5 is not None and n95 is not None else None
        nmax = r["checks"][-1]
        h = _at(r, r["n_grid"] // 2, "bracketed")
        verdicts.append((name + " (bracket given)", both is not None and both <= r["n_grid"] / 2,
                         both / r["n_grid"] if both else None))
        L.append(f"| {name} | {r['n_grid']} | {both if both else f'> {nmax}'} | "
                 f"{_pct(both / r['n_grid']) if both else '> ' + _pct(nmax / r['n_grid'])} | "
                 f"{h['phi5_width']:.3f} / {h['phi95_width']:.3f} | "
                 f"{_pct(h['phi5_coverage'])} / {_pct(h['phi95_coverage'])} |")
    L += ["", "## Verdict", ""]
    met = [v[0] for v in verdicts if v[1]]
    missed = [f"{v[0]} ({_pct(v[2]) if v[2] else 'not reached'} of the grid's trials)"
              for v in verdicts if not v[1]]
    L.append("Target: the grid's widths with ≤ 50 % of its trials. "
             + (f"Met: {', '.join(met)}. " if met else "Met for no shape. ")
             + (f"**Not met**: {'; '.join(missed)}." if missed else ""))
    keys = ("phi5_coverage", "phi95_coverage")
    cov_g = [r["grid"][k] for r in results.values() for k in keys]
    cov_a = [_at(r, r["n_grid"])[k] for r in results.values() for k in keys]
    cov_h = [_at(r, r["n_grid"] // 2)[k] for r in results.values() for k in keys]
    low = [f"{name} {'φ̄5' if k.startswith('phi5') else 'φ̄95'} {lab} {_pct(v)}"
           for name, r in results.items() for k in keys
           for lab, v in (("grid", r["grid"][k]), ("adaptive", _at(r, r["n_grid"])[k]),
                          ("bracketed", _at(r, r["n_grid"], "bracketed")[k]))
           if not 0.90 <= v <= 0.98]
    se = np.sqrt(0.95 * 0.05 / meta["n_rep"])
    L += ["", f"Coverage (required 90–98 %): grid {_pct(min(cov_g))}–{_pct(max(cov_g))}; adaptive "
          f"at the grid's trial count {_pct(min(cov_a))}–{_pct(max(cov_a))}, at half of it "
          f"{_pct(min(cov_h))}–{_pct(max(cov_h))} (φ̄5 and φ̄95, all shapes; one coverage from "
          f"{meta['n_rep']} campaigns has a standard error of about {_pct(se)}). Early rounds "
          "(20–30 trials) cover less; see the last table. "
          + (f"Outside 90–98 % at the grid's trial count: {'; '.join(low)}." if low
             else "Every coverage at the grid's trial count is within 90–98 %."), "",
          "## Every checkpoint", "",
          "| shape | adaptive trials | φ̄5 width | φ̄95 width | coverage φ̄5 | coverage φ̄95 |",
          "|---|---|---|---|---|---|"]
    for name, r in results.items():
        L.append(f"| {name} (grid) | {r['n_grid']} | {r['grid']['phi5_width']:.3f} | "
                 f"{r['grid']['phi95_width']:.3f} | {_pct(r['grid']['phi5_coverage'])} | "
                 f"{_pct(r['grid']['phi95_coverage'])} |")
        for n in r["checks"]:
            a = r["adaptive"][n]
            L.append(f"| {name} | {n} | {a['phi5_width']:.3f} | {a['phi95_width']:.3f} | "
                     f"{_pct(a['phi5_coverage'])} | {_pct(a['phi95_coverage'])} |")
    L += ["", "Grid φ̄ per shape: " + "; ".join(
        f"{name}: " + ", ".join(f"{p:g}" for p in r["grid_phis"]) for name, r in results.items()),
        ""]
    return "\n".join(L)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m analysis.adaptive_study",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--doc", default=None, help="write the page here (default: print it)")
    ap.add_argument("--png", default=None, help="figure path (default: next to --doc)")
    ap.add_argument("--n-rep", type=int, default=200, help="simulated campaigns per shape")
    ap.add_argument("--n-boot", type=int, default=200, help="bootstrap resamples per fit")
    ap.add_argument("--batch", type=int, default=10, help="trials per adaptive round")
    ap.add_argument("--seed", type=int, default=2023)
    a = ap.parse_args(argv)
    for k in ("n_rep", "n_boot", "batch"):
        if getattr(a, k) < 1:
            ap.error(f"--{k.replace('_', '-')} must be ≥ 1")
    t0 = time.perf_counter()
    allowed = allowed_values(0.01, 0.36, 0.01)
    results = {name: run_shape(p5, p95, a.n_rep, a.n_boot, a.batch, [a.seed, i], allowed)
               for i, (name, p5, p95) in enumerate(SHAPES)}
    meta = {"n_rep": a.n_rep, "n_boot": a.n_boot, "batch": a.batch, "seed": a.seed,
            "seconds": time.perf_counter() - t0}
    doc = Path(a.doc) if a.doc else None
    png = Path(a.png) if a.png else (doc.with_suffix(".png") if doc else Path("adaptive-sampling.png"))
    plot(results, str(png))
    rel = png.name if doc is None else str(Path(png).resolve().relative_to(doc.resolve().parent)) \
        if Path(png).resolve().is_relative_to(doc.resolve().parent) else str(png)
    text = render(results, rel, meta)
    if doc:
        doc.write_text(text, encoding="utf-8")
    else:
        print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
