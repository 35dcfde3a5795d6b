"""The reproduction page: one row per claim of the paper (``campaigns/reproduction/claims.yaml``)
with our value, its interval, n, tier and scene and the verdict computed from the claim's rules
(:mod:`analysis.verdicts`); figures P(φ̄) at the reference case, P against w/d and φ̄5 against St
where data exist; and what the reduced local campaigns can and cannot decide.

``python -m analysis.reproduction STORES... --claims FILE --doc docs/reproduction.md``
(``make reproduction-page`` collects the stores first). Each STORE is a store directory with a
``dataset.nc`` (``clog collect``) or a dataset file; a store without one is listed as such. A
claims file that does not validate is one line naming the field, exit 2, nothing written.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import math
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import xarray as xr

from .tiers import budget_table, write_page
from .verdicts import (NO_DATA, counts, evaluate, phi5_of, scene_bias, select, wilson)

COMMAND = "python -m analysis.reproduction"


def load_stores(paths) -> tuple[dict[str, xr.Dataset], list[str]]:
    """{campaign name: dataset} of the stores that have a dataset, and the paths that have none."""
    out, missing = {}, []
    for p in paths:
        p = Path(p)
        f = p / "dataset.nc" if p.is_dir() else p
        if not f.is_file():
            missing.append(str(p))
            continue
        with xr.open_dataset(f) as ds:
            ds = ds.load()
        out[str(ds.attrs.get("campaign_name", p.name))] = ds
    return out, missing


def _save(fig, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")


def _label(name: str, ds: xr.Dataset) -> str:
    b = scene_bias(str(ds.attrs.get("reduced_scene_differs", "none")))
    return f"{name} ({ds.attrs.get('fidelity', '?')}{', reduced scene' if b.reduced else ''})"


def _count_points(ax, points, i: int, dx: float, label: str) -> None:
    """P = clogged/done with its Wilson 95 % interval at each x of ``points`` [(x, clogged,
    done)] of the ``i``-th campaign, shifted by ``i``·``dx`` so campaigns at one x stay apart;
    markers only (a line between points would read as P between them, which no trial
    measured), each labelled "c/d", the labels of campaign i one text line above those of i − 1."""
    pts = [(x, c, d) for x, c, d in points if d]
    if not pts:
        return
    x = np.array([q[0] for q in pts]) + i * dx
    p = np.array([c / d for _, c, d in pts])
    w = np.array([wilson(c, d) for _, c, d in pts])
    bars = ax.errorbar(x, p, yerr=[p - w[:, 0], w[:, 1] - p], fmt="o", capsize=3, label=label)
    for xi, pi, (_, c, d) in zip(x, p, pts):
        ax.annotate(f"{c}/{d}", (xi, pi), textcoords="offset points", xytext=(5, 3 + 10 * i),
                    fontsize=7, color=bars[0].get_color())
    ax.margins(x=0.1)


def figure_p_phi(datasets: dict, names: list[str], path: Path) -> bool:
    """P(φ̄) with Wilson intervals per campaign of the reference case; False when no data."""
    have = [n for n in names if n in datasets]
    if not have:
        return False
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    for i, n in enumerate(have):
        ds = datasets[n]
        pts = [(phi, *counts(select(ds, {"phi": phi})))
               for phi in np.atleast_1d(np.asarray(ds["phi"], dtype=float))]
        _count_points(ax, pts, i, 0.001, _label(n, ds))
    ax.axvline(0.07, color="0.6", ls=":", label="φ̄ 0.07 (figure 9c)")
    ax.set_xlabel("φ̄")
    ax.set_ylabel("P(clog), Wilson 95 %")
    ax.set_ylim(-0.05, 1.05)
    ax.set_title("Reference case w/d 1.8, G 8 MPa/m")
    ax.legend(fontsize=7)
    _save(fig, path)
    plt.close(fig)
    return True


def figure_p_width(datasets: dict, names: list[str], phi: float, path: Path) -> bool:
    have = [n for n in names if n in datasets and "w_d" in datasets[n].coords]
    if not have:
        return False
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    for i, n in enumerate(have):
        ds = datasets[n]
        pts = []
        for w in np.atleast_1d(np.asarray(ds["w_d"], dtype=float)):
            sub = select(ds, {"w_d": w, "phi": phi})
            if sub is not None:
                pts.append((w, *counts(sub)))
        _count_points(ax, pts, i, 0.01, _label(n, ds))
    ax.axvline(2.6, color="0.6", ls=":", label="w/d* 2.6 (paper)")
    ax.set_xlabel("w/d")
    ax.set_ylabel(f"P(clog) at φ̄ {phi:g}, Wilson 95 %")
    ax.set_ylim(-0.05, 1.05)
    ax.set_title("Width regions at constant G 8 MPa/m")
    ax.legend(fontsize=7)
    _save(fig, path)
    plt.close(fig)
    return True


def _st(ds: xr.Dataset) -> float:
    for k in ("St", "derived_St"):
        if k in ds:
            v = np.unique(np.asarray(ds[k], dtype=float).ravel())
            if v.size == 1:
                return float(v[0])
    return math.nan


def figure_phi5_st(datasets: dict, names: list[str], path: Path, n_boot: int) -> bool:
    pts = []
    for n in names:
        if n not in datasets:
            continue
        f = phi5_of(datasets[n], {}, 1, n_boot)
        st = _st(datasets[n])
        if f is None or not math.isfinite(st) or not math.isfinite(f.value):
            continue
        pts.append((n, st, f))
    if not pts:
        return False
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    for n, st, f in pts:
        lo = f.lo if math.isfinite(f.lo) else 0.0
        hi = f.hi if math.isfinite(f.hi) else 0.36
        ax.errorbar([st], [f.value], yerr=[[f.value - lo], [hi - f.value]], fmt="o", capsize=3,
                    label=_label(n, datasets[n]))
    ax.set_xscale("log")
    ax.set_xlabel("St")
    ax.set_ylabel("φ̄5, bootstrap 95 % CI")
    ax.set_title("φ̄5 against St, w/d 1.8")
    ax.legend(fontsize=7)
    _save(fig, path)
    plt.close(fig)
    return True


def sweep_section(datasets: dict, n_boot: int) -> list[str]:
    """φ̄5 and φ̄95 with their bootstrap 95 % CIs for every dataset with a φ̄ sweep (analysis.fit)."""
    from .fit import fit_dataset
    from .phi_range import phi_text
    L = ["## φ̄5 and φ̄95 of the φ̄ sweeps", ""]
    sweeps = {n: ds for n, ds in datasets.items() if ds.sizes.get("phi", 1) > 1}
    if not sweeps:
        return L + ["No dataset with more than one φ̄ yet (the reference case and the high-St "
                    "branch are the sweeps).", ""]
    L += ["Logistic fit of clogged on φ̄ per grid point (eq. 4.1), BCa bootstrap 95 % CIs "
          f"({n_boot} resamples); a value outside the tested φ̄ is marked.", "",
          "| campaign | point | φ̄5 | 95 % CI | φ̄95 | 95 % CI | clogged / done | fit |",
          "|---|---|---|---|---|---|---|---|"]
    for name, ds in sweeps.items():
        f = fit_dataset(ds, (0.05, 0.95), n_boot=n_boot)
        dims = [d for d in f["n_trials"].dims]
        for idx in np.ndindex(*[f.sizes[d] for d in dims]):
            sel = dict(zip(dims, idx))
            g = f.isel(sel)
            point = ", ".join(f"{d} {float(f[d][i]):g}" for d, i in sel.items()) or "–"

            def txt(v):
                return phi_text(g[v], g[v + "_flag"], g[v + "_unclipped"], 3)
            L.append(f"| {_label(name, ds)} | {point} | {txt('phi5')} | [{txt('phi5_lo')}, {txt('phi5_hi')}] | "
                     f"{txt('phi95')} | [{txt('phi95_lo')}, {txt('phi95_hi')}] | "
                     f"{int(g['n_clogged'])} / {int(g['n_trials'])} | {str(g['method'].values)}"
                     f"{', ' + str(g['censored'].values) if str(g['censored'].values) != 'none' else ''} |")
    return L + [""]


def arch_section(datasets: dict) -> list[str]:
    """The arch size at clog per campaign and w/d, against the paper's n = ⌈w/d⌉ + 1 (§5) and its
    figure 14 (n 2 or 3 at w/d 1.8, n 4 at 2.4)."""
    from .verdicts import arch_sizes, sizes_text, select
    L = ["## Arch size at clog", "",
         "The arch census of each clogged trial (`arch_n`: particles in the shortest wall-to-wall "
         "contact chain of the most downstream spanning set of stationary particles) per w/d, "
         "against the paper's rule n = ⌈w/d⌉ + 1 (§5; figure 14 shows n 2 or 3 at w/d 1.8 and 4 at "
         "2.4).", ""]
    rows = []
    for name, ds in datasets.items():
        if "arch_n" not in ds or "w_d" not in ds.coords:
            continue
        for w in np.atleast_1d(np.asarray(ds["w_d"], dtype=float)):
            got = arch_sizes(select(ds, {"w_d": float(w)}))
            if got is None or not (sum(got[0].values()) + got[1]):
                continue
            rows.append(f"| {_label(name, ds)} | {w:g} | {math.ceil(w - 1e-9) + 1} | "
                        f"{sizes_text(*got)} |")
    if not rows:
        return L + ["No clogged trial with an arch census yet.", ""]
    return L + ["| campaign | w/d | paper's n = ⌈w/d⌉ + 1 | arch sizes of the clogs (trials) |",
                "|---|---|---|---|"] + rows + [""]


def local_section(claims, local_dir: Path | None) -> list[str]:
    """What the reduced local campaigns can and cannot decide, from their campaign files."""
    from clogcampaign.errors import CampaignError
    from clogcampaign.spec import load_campaign, scene_differences
    L = ["## What the reduced local run can decide", ""]
    if local_dir is None or not local_dir.is_dir():
        return L + ["No local campaign directory given.", ""]
    specs = {}
    for f in sorted(local_dir.glob("*.yaml")):
        try:
            spec, _ = load_campaign(f)
        except CampaignError as exc:
            return L + [f"Local campaign {f.name} does not validate: {exc.one_line()}", ""]
        specs[spec.name] = (f, spec)
    L += [f"From the campaign files in `{local_dir}`. A reduced scene decides a rule only in the "
          "direction its reduction cannot fake: a smaller h/d or shorter cell raises P (it can "
          "confirm \"no clogging\", refute \"clogging\"); a shorter D̄ lowers P (it can confirm "
          "\"clogging\", refute \"no clogging\"); a trend rule in a reduced scene is provisional. "
          "A cheaper tier decides only within its measured error budget (table below), and its "
          "lattice snaps walls and ridges to whole nodes, so the realised w/d and ridge height a/d "
          "differ from the nominal ones (column 4) in a direction that can raise or lower P.", "",
          "| claim | local campaign | tier | realised w/d (lattice) | reduction | trials "
          "| projected cost (`clog plan`), h | can decide | cannot decide |",
          "|---|---|---|---|---|---|---|---|---|"]
    from clogcampaign.collect import fidelity_attrs
    from clogcampaign.plan import plan_table
    cost = {}
    for name, (f, spec) in specs.items():
        info, prow = plan_table(spec)
        secs = [r.get("est_trial_s") for r in prow]
        geo = "; ".join(dict.fromkeys(
            f"{r['w_d']:g} → {r['w_d_effective']:.3f}, a/d {r['a_d_effective']:.3f}"
            for r in prow if "w_d" in r and "w_d_effective" in r))
        cost[name] = (info["trials"], sum(secs) * spec.trials / 3600
                      if all(s is not None for s in secs) else math.nan, geo or "–")
    for cl in claims.claims:
        local = [c for c in cl.campaigns if c in specs]
        if not local:
            trend = any(r.direction == "trend" for r in claims.rules[cl.id])
            why = ("a trend claim keeps the full scene (a reduced run would only be provisional)"
                   if trend else "no local campaign reads it")
            L.append(f"| {cl.id} | – | – | – | – | – | – | nothing | the claim: {why} |")
            continue
        for name in local:
            f, spec = specs[name]
            diffs = scene_differences(spec.scene)
            b = scene_bias(diffs)
            can, cannot = [], []
            for r in claims.rules[cl.id]:
                d = r.direction
                if b.unknown or (b.raises and b.lowers):
                    cannot.append(f"{r.kind()} (either way)")
                elif d == "trend":
                    cannot.append(f"{r.kind()} (trend: provisional only)")
                else:
                    ok_pass, ok_fail = ((not b.raises, not b.lowers) if d == "clogging"
                                        else (not b.lowers, not b.raises))
                    what = r.kind() + (f" at {', '.join(f'{k} {v:g}' for k, v in r.at.items())}"
                                       if r.at else "")
                    if ok_pass:
                        can.append(f"{what}: a pass")
                    if ok_fail:
                        can.append(f"{what}: a failure")
                    if not ok_pass:
                        cannot.append(f"{what}: a pass")
                    if not ok_fail:
                        cannot.append(f"{what}: a failure")
            L.append(f"| {cl.id} | {name} (`{f.name}`) | {spec.scene.fidelity} | {cost[name][2]} | "
                     f"{'; '.join(diffs) or 'none'} | {cost[name][0]} | {cost[name][1]:.2f} | "
                     f"{'; '.join(can) or '–'} | "
                     f"{'; '.join(cannot) or '–'} |")
    total = sum(c[1] for c in cost.values())
    L += ["", f"Projected cost of the local run in all: {total:.2f} core-hours (`clog plan`'s cost "
          "model: the tier's measured seconds per step × steps to D̄ stop × fluid nodes; an upper "
          "bound, as a clogged trial stops early).", ""]
    cells = [SimpleNamespace(scene="", phi=0.0, tier=spec.scene.fidelity,
                             budget=fidelity_attrs(spec)["fidelity_budget"]) for _, spec in specs.values()]
    return L + [f"The local campaigns' tier{'s' if len({c.tier for c in cells}) > 1 else ''}, "
                "measured error budget per verification case (a local row's verdict holds only within it; the "
                "clogging-level check of the tiers is docs/tier-check.md):", ""] \
        + budget_table(cells)[4:]


def ablation_sections(claims, rows, root: Path = Path(".")) -> list[str]:
    """For each claim with an ``ablations`` study: what its comparisons find moves P, computed
    from the same records as docs/reference-case.md (:func:`analysis.reference_case.moves_p_rows`),
    under the claim's verdicts. ValueError (one line) for a study file that does not validate."""
    from .reference_case import moves_p_items
    from .study import load_study, open_store
    L, cache = [], {}

    def ds_of(store):
        if store not in cache:
            cache[store] = open_store(root, store)
        return cache[store]

    for cl in claims.claims:
        if not cl.ablations:
            continue
        study = load_study(root / cl.ablations)
        verdicts = "; ".join(f"{r.campaign}: {r.verdict}" for r in rows if r.claim == cl.id) or "no row"
        moves = moves_p_items(study, ds_of)
        L += [f"## Ablations of claim {cl.id}", "",
              f"Verdicts: {verdicts}. Comparisons from `{cl.ablations}` (the page it generates is "
              "docs/reference-case.md, where each has its scene, seeds and trials), recomputed here "
              "from the same records: each ablation's effect on P with its Newcombe 95 % interval. "
              "No parameter is tuned to the paper; these say which modelling choices move P.", ""]
        L += moves or ["No comparison has trials yet.", ""]
    return L


def render(claims, rows, datasets, sources, missing, figures, local_lines, claims_path,
           sweep=(), local_dir="", ablations=()) -> str:
    now = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    L = [f"# {claims.title}", "",
         f"Generated by `{COMMAND} {' '.join(sources)} --claims {claims_path} --local {local_dir} --doc …` "
         f"(`make reproduction-page`) on {now}. Do not edit by hand: every number and verdict is "
         "computed from the claims file and the collected datasets.", "",
         "The verdict of each row is computed from the claim's rules (all must hold) on the trials "
         "with status done: P = N_clog/N_done with its Wilson 95 % interval, φ̄5 with its BCa "
         "bootstrap 95 % CI. **not enough trials**: a rule's outcome is still open with the trials "
         "done; **not decided by this scene**: the scene's reduction could have produced the "
         "outcome; **no data**: no campaign of the claim has a dataset yet. A reduced-scene row "
         "(scene column) is never the paper's numbers. A row whose campaign ends in *(pooled)* "
         "reads the trials of the claim's pooled campaigns as one sample: they hold the same "
         "scene, tier, model and derived quantities at the point, and no seed twice "
         "(`analysis.verdicts.pool_obstacle`; a pool that fails this says *not pooled* and why).", ""]
    if missing:
        L += ["Stores given without a dataset (not collected or not run): "
              + ", ".join(f"`{m}`" for m in missing) + ".", ""]
    L += ["| claim | paper (source) | campaign | ours (interval) | n | tier | scene | verdict | rules |",
          "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        scene = f"**reduced**: {r.scene}" if r.reduced else r.scene
        verdict = r.verdict if r.verdict != NO_DATA else "no data (not run yet)"
        L.append(f"| **{r.claim}**: {r.title} | {r.paper_value} ({r.source}) | {r.campaign} | "
                 f"{r.ours} | {r.n} | {r.tier} | {scene} | {verdict} | {'; '.join(r.rules) or '–'} |")
    L.append("")
    L += ["## Rules", ""]
    for cl in claims.claims:
        L.append(f"- **{cl.id}** ({cl.statistic}): "
                 + "; ".join(_rule_text(r) for r in claims.rules[cl.id]))
    L.append("")
    L += list(sweep)
    L += list(ablations)
    L += ["## Figures", ""]
    for title, fname, why in figures:
        L += [f"### {title}", ""]
        L += [f"![{title}]({fname})" if fname else f"No figure: {why}.", ""]
    L += local_lines
    cells = [SimpleNamespace(scene="", phi=0.0, tier=str(ds.attrs.get("fidelity", "?")),
                             budget=str(ds.attrs.get("fidelity_budget", ""))) for ds in datasets.values()]
    L += budget_table(cells) or ["## Measured error budget of the tiers", "",
                                 "No dataset yet: see `docs/speed-vs-error.md` for each tier's budget.", ""]
    return "\n".join(L)


def _rule_text(r) -> str:
    at = ", ".join(f"{'φ̄' if k == 'phi' else k} {v:g}" for k, v in r.at.items())
    k = r.kind()
    text = {"at_least": lambda: f"≥ {r.at_least} of {r.of} clog (with more trials done: the same fraction)",
            "none_of": lambda: f"0 of {r.none_of} clog",
            "P_below": lambda: f"N_clog/N_done < {r.P_below:g} (with ≥ {r.of} trials)",
            "P_at_least": lambda: f"Wilson 95 % upper end ≥ {r.P_at_least:g} (with ≥ {r.of} trials)",
            "phi5_above": lambda: (f"φ̄5 above claim {r.phi5_above.claim}'s φ̄5"
                                   + (" beyond both bootstrap CIs" if r.phi5_above.beyond_ci else "")
                                   + f" ({r.of} trials per φ̄)"),
            "w_star": lambda: f"widest clogging w/d is {r.w_star:g}, every wider tested w/d 0 of {r.of}",
            "arch_n_in": lambda: (f"of ≥ {r.of} censused clogs, a share ≥ {r.share:g} has arch size n in "
                                  "{" + ", ".join(str(n) for n in r.arch_n_in) + "}")}[k]()
    return f"{text} at {at}" if at else text


def main(argv=None) -> int:
    from clogcampaign.claims import load_claims
    from clogcampaign.errors import CampaignError
    ap = argparse.ArgumentParser(prog=COMMAND, description=__doc__.splitlines()[0])
    ap.add_argument("stores", nargs="*", help="store directories (with dataset.nc) or dataset files")
    ap.add_argument("--claims", required=True, help="the claims file (campaigns/reproduction/claims.yaml)")
    ap.add_argument("--doc", default=None, help="write the markdown page here (default: print it)")
    ap.add_argument("--local", default="campaigns/reproduction/local",
                    help="directory of the reduced local campaigns (default: %(default)s)")
    ap.add_argument("--n-boot", type=int, default=1000, help="bootstrap resamples (default 1000)")
    a = ap.parse_args(argv)
    try:
        claims = load_claims(a.claims)
    except CampaignError as exc:
        print(f"error: {exc.one_line()}", file=sys.stderr)
        return 2
    datasets, missing = load_stores(a.stores)
    rows = evaluate(claims, datasets, n_boot=a.n_boot)
    fig_dir = Path(a.doc).with_suffix("") if a.doc else None
    ref = next((c.campaigns for c in claims.claims if c.id == "reference"), [])
    wid = [n for c in claims.claims if c.id.startswith("width") for n in c.campaigns]
    st = list(dict.fromkeys(ref + [n for c in claims.claims if c.statistic == "phi5" for n in c.campaigns]))
    figures = []
    specs = [("P(φ̄) at the reference case", "p-phi-reference.png",
              lambda p: figure_p_phi(datasets, ref, p), "no reference-case dataset yet"),
             ("P against w/d at φ̄ 0.36", "p-width.png",
              lambda p: figure_p_width(datasets, list(dict.fromkeys(wid)), 0.36, p),
              "no width dataset yet"),
             ("φ̄5 against St", "phi5-st.png",
              lambda p: figure_phi5_st(datasets, st, p, a.n_boot),
              "no campaign of the reference case or the high-St branch has yet a finite φ̄5 and one St")]
    for title, fname, draw, why in specs:
        if fig_dir is not None and draw(fig_dir / fname):
            figures.append((title, f"{fig_dir.name}/{fname}", ""))
        else:
            figures.append((title, "", why if fig_dir is not None else "no --doc given"))
    try:
        ablations = ablation_sections(claims, rows)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    text = render(claims, rows, datasets, [str(s) for s in a.stores], missing, figures,
                  local_section(claims, Path(a.local) if a.local else None), a.claims,
                  sweep_section(datasets, a.n_boot) + arch_section(datasets), a.local, ablations)
    write_page(text, a.doc)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
