"""Clogging-level check of the fidelity tiers (issue 7): does a cheaper tier change P(clog)?

Input: collected campaign datasets (``dataset.nc``, docs/dataset.md) of the same reduced scenes run
at different tiers (``fidelity`` attribute). For each scene, φ̄ and tier: clogged / done trials,
P = N_clog / N_done with its Wilson 95 % interval; for each cheaper tier against the paper tier at
the same scene and φ̄: Fisher's exact test and Barnard's exact test (two-sided) of equal P, the
difference with its Newcombe (hybrid Wilson) 95 % interval, and the statement
"changes P beyond sampling error: yes/no (p = …)" (yes when Fisher's p < 0.05). Holm-adjusted
p-values over all comparisons are given beside.

``python -m analysis.tiers DIR_OR_NC ... --doc docs/tier-check.md`` writes the page from the
datasets (every number generated). Failed and pending trials are counted, never used as outcomes.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr
from scipy import stats
from statsmodels.stats.multitest import multipletests
from statsmodels.stats.proportion import confint_proportions_2indep, proportion_confint

ALPHA = 0.05
TIER_ORDER = ("paper", "standard", "screening", "custom")
#: Grid coordinates that identify a scene (besides the scene block); phi is the compared axis.
SCENE_AXES = ("w_d", "St", "G", "Ad_w", "Ad_p", "A132", "A131", "mu", "d")


@dataclass
class Cell:
    """Outcomes of one (scene, φ̄, tier)."""

    scene: str
    phi: float
    tier: str
    clogged: int
    done: int
    failed: int
    pending: int
    phi_achieved: float            # mean over done trials
    wall_time: float               # median wall seconds per done trial
    campaign: str
    numerics: str
    geometry: str = ""             # the test cell as the lattice resolves it (w/d, a/d snapped)
    budget: str = ""               # the dataset's fidelity_budget attribute (JSON or "not measured")
    d_clog: tuple = ()             # D at clog of the clogged trials, sorted

    @property
    def p(self) -> float:
        return self.clogged / self.done if self.done else math.nan

    def wilson(self, level: float = 0.95) -> tuple[float, float]:
        if not self.done:
            return (math.nan, math.nan)
        lo, hi = proportion_confint(self.clogged, self.done, alpha=1 - level, method="wilson")
        return float(lo), float(hi)


@dataclass
class Comparison:
    scene: str
    phi: float
    tier: str                      # the cheaper tier, compared with paper
    ref: Cell
    cell: Cell
    p_fisher: float
    p_barnard: float
    diff: float                    # P_tier − P_paper
    diff_ci: tuple[float, float]
    p_holm: float = math.nan

    @property
    def changes(self) -> bool:
        return bool(self.p_fisher < ALPHA)

    def statement(self) -> str:
        return (f"changes P beyond sampling error: {'yes' if self.changes else 'no'} "
                f"(Fisher p = {self.p_fisher:.3g}, Barnard p = {self.p_barnard:.3g})")


def _scalar_coord(ds: xr.Dataset, name: str):
    if name in ds.coords and ds[name].size == 1:
        return float(np.asarray(ds[name]).ravel()[0])
    return None


def scene_label(ds: xr.Dataset) -> str:
    """A tier-independent label of the dataset's scene: its non-φ grid values and the scene's
    departures from the paper's (``reduced_scene_differs``)."""
    parts = []
    for ax in SCENE_AXES:
        v = _scalar_coord(ds, ax)
        if v is not None:
            parts.append(f"{ax}={v:g}")
        elif ax in ds.coords and ds[ax].size > 1:
            raise ValueError(f"{ds.attrs.get('campaign_name')}: axis {ax} has several values; "
                             "give one scene per dataset (φ̄ is the only varied axis)")
    return ", ".join(parts) + f" | {ds.attrs.get('reduced_scene_differs', '?')}"


def lattice_geometry(ds: xr.Dataset) -> str:
    """w/d, ridge height a/d and the recess-to-recess width W_r = w + a of the dataset's test cell
    as its lattice resolves them (walls and ridges snap to nodes, so a tier changes the geometry
    too), from the ``derived_w_d_effective``/``derived_a_d_effective`` variables ``clog collect``
    writes; "" when the dataset carries none (e.g. synthetic data)."""
    w, a = ds.get("derived_w_d_effective"), ds.get("derived_a_d_effective")
    if w is None or a is None:
        return ""
    w = np.unique(np.asarray(w, dtype=float).ravel())
    a = np.unique(np.asarray(a, dtype=float).ravel())
    if w.size != 1 or a.size != 1:
        raise ValueError(f"{ds.attrs.get('campaign_name')}: several lattice geometries; "
                         "give one scene per dataset")
    return f"w/d {w[0]:.3f}, a/d {a[0]:.3f}, W_r {w[0] + a[0]:.3f} d"


def cells_of(ds: xr.Dataset) -> list[Cell]:
    """One Cell per φ̄ of a dataset whose only multi-valued axis is phi."""
    for dim in ds["clogged"].dims:
        if dim not in ("phi", "trial") and ds.sizes[dim] > 1:
            raise ValueError(f"{ds.attrs.get('campaign_name')}: dimension {dim} has several values; "
                             "give one scene per dataset")
    scene = scene_label(ds)
    tier = str(ds.attrs.get("fidelity", "unknown"))
    numerics = (f"d/δx {ds.attrs.get('numerics_resolution', '?')}, "
                f"{str(ds.attrs.get('numerics_collision', '?')).upper()} τ {ds.attrs.get('numerics_tau', '?')}, "
                f"{ds.attrs.get('numerics_precision', '?')}")
    geometry = lattice_geometry(ds)
    out = []
    for phi in np.asarray(ds["phi"]).ravel():
        sel = {d: 0 for d in ds["clogged"].dims if d not in ("phi", "trial")}
        sub = ds.isel(sel).sel(phi=phi)
        status = np.asarray(sub["status"]).astype(str)
        done = status == "done"
        clog = np.asarray(sub["clogged"]).astype(bool) & done
        pa = np.asarray(sub["phi_achieved"], dtype=float)[done]
        wt = np.asarray(sub["wall_time"], dtype=float)[done]
        dc = (tuple(sorted(float(x) for x in np.asarray(sub["D_clog"], dtype=float)[clog]))
              if "D_clog" in sub else ())
        out.append(Cell(scene=scene, phi=float(phi), tier=tier, clogged=int(clog.sum()),
                        done=int(done.sum()), failed=int((status == "failed").sum()),
                        pending=int((status == "pending").sum()),
                        phi_achieved=float(np.nanmean(pa)) if pa.size else math.nan,
                        wall_time=float(np.nanmedian(wt)) if wt.size else math.nan,
                        campaign=str(ds.attrs.get("campaign_name", "")), numerics=numerics,
                        geometry=geometry, budget=str(ds.attrs.get("fidelity_budget", "")),
                        d_clog=dc))
    return out


def compare(ref: Cell, cell: Cell) -> Comparison:
    """Fisher and Barnard exact tests (two-sided) of P_cell = P_ref, and the Newcombe interval of
    the difference. Needs ≥ 1 done trial in each."""
    table = [[cell.clogged, cell.done - cell.clogged], [ref.clogged, ref.done - ref.clogged]]
    p_f = float(stats.fisher_exact(table, alternative="two-sided")[1])
    if (cell.clogged + ref.clogged) in (0, cell.done + ref.done):
        p_b = 1.0                  # both all-clogged or both none: no evidence of a difference
    else:
        p_b = float(stats.barnard_exact(table, alternative="two-sided").pvalue)
    lo, hi = confint_proportions_2indep(cell.clogged, cell.done, ref.clogged, ref.done,
                                        method="newcomb", compare="diff", alpha=ALPHA)
    return Comparison(scene=cell.scene, phi=cell.phi, tier=cell.tier, ref=ref, cell=cell,
                      p_fisher=min(p_f, 1.0), p_barnard=min(p_b, 1.0), diff=cell.p - ref.p,
                      diff_ci=(float(lo), float(hi)))


def comparisons(cells: list[Cell]) -> list[Comparison]:
    """Every cheaper tier against paper at the same scene and φ̄ (both with done trials);
    Holm-adjusted Fisher p over the whole list."""
    ref = {(c.scene, c.phi): c for c in cells if c.tier == "paper"}
    out = []
    for c in sorted(cells, key=_key):
        r = ref.get((c.scene, c.phi))
        if c.tier != "paper" and r is not None and r.done and c.done:
            out.append(compare(r, c))
    if out:
        adj = multipletests([c.p_fisher for c in out], alpha=ALPHA, method="holm")[1]
        for c, a in zip(out, adj):
            c.p_holm = float(a)
    return out


def _key(c: Cell):
    t = TIER_ORDER.index(c.tier) if c.tier in TIER_ORDER else len(TIER_ORDER)
    return (c.scene, c.phi, t)


def load(paths) -> list[xr.Dataset]:
    out = []
    for p in paths:
        p = Path(p)
        f = p / "dataset.nc" if p.is_dir() else p
        if not f.is_file():
            raise FileNotFoundError(f"no dataset at {f} (run `clog collect` on the store)")
        with xr.open_dataset(f) as ds:
            out.append(ds.load())
    return out


def fmt_number(x, nd=2) -> str:
    """``x`` with ``nd`` decimals; an en dash for None or NaN."""
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{nd}f}"


def render(cells: list[Cell], comps: list[Comparison], sources: list[str], note: str = "") -> str:
    """The markdown page (every number from ``cells``/``comps``)."""
    now = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    L = ["# Clogging-level check of the fidelity tiers", "",
         f"Generated by `python -m analysis.tiers` on {now} from: "
         + ", ".join(f"`{s}`" for s in sources) + ". Do not edit by hand.", "",
         "For each reduced scene and φ̄: clogged/done trials per tier, P with its Wilson 95 % "
         "interval; each cheaper tier against the paper tier (d/δx 10, BGK τ 1, f64) at the same "
         "scene and φ̄ by Fisher's and Barnard's exact tests (two-sided) and the Newcombe 95 % "
         f"interval of P_tier − P_paper. \"Changes P beyond sampling error\" means Fisher p < {ALPHA}; "
         "Holm-adjusted p over all comparisons is given beside. A \"no\" is only as strong as the "
         "interval of the difference: a change smaller than its bounds is not excluded.", ""]
    if note:
        L += [note, ""]
    L += ["Failed trials (numerical failure, never an outcome) and pending trials are counted and not "
          "used. Lattice geometry is the aperture w/d and ridge height a/d as the tier's lattice resolves "
          "them (walls and ridges snap to nodes, so a tier also changes the geometry by up to half a "
          "node). φ̄ achieved is the mean injection-region solid fraction of the done trials; wall s is "
          "the median wall time per done trial as recorded (shared, loaded machine: indicative only).", ""]
    scenes = list(dict.fromkeys(c.scene for c in sorted(cells, key=_key)))
    for s in scenes:
        grid, _, red = s.partition(" | ")
        L += [f"## Scene: {grid}", "", f"Reduced scene: {red}", "",
              "| φ̄ | tier | numerics | lattice geometry | clogged / done | failed | pending | P | Wilson 95 % | φ̄ achieved | D at clog | wall s | campaign |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for c in sorted((c for c in cells if c.scene == s), key=_key):
            lo, hi = c.wilson()
            L.append(f"| {c.phi:g} | {c.tier} | {c.numerics} | {c.geometry or '–'} | {c.clogged} / {c.done} | {c.failed} | "
                     f"{c.pending} | {fmt_number(c.p)} | [{fmt_number(lo)}, {fmt_number(hi)}] | {fmt_number(c.phi_achieved, 3)} | "
                     f"{', '.join(f'{x:.1f}' for x in c.d_clog) or '–'} | "
                     f"{fmt_number(c.wall_time, 1)} | {c.campaign} |")
        L.append("")
        mine = [k for k in comps if k.scene == s]
        if mine:
            L += ["| φ̄ | tier vs paper | P_tier − P_paper | Newcombe 95 % | Fisher p | Barnard p | Holm p | statement |",
                  "|---|---|---|---|---|---|---|---|"]
            for k in mine:
                L.append(f"| {k.phi:g} | {k.tier} | {k.diff:+.2f} | [{k.diff_ci[0]:+.2f}, {k.diff_ci[1]:+.2f}] | "
                         f"{k.p_fisher:.3g} | {k.p_barnard:.3g} | {k.p_holm:.3g} | {k.statement()} |")
        else:
            L.append("No comparison: the paper tier or the cheaper tier has no done trial at any φ̄ here.")
        L.append("")
    L += budget_table(cells)
    short = [c for c in cells if c.done < 20]
    L += ["## Trials per cell", ""]
    if short:
        L.append("A tier comparison needs ≥ 20 trials per tier; these cells have fewer done trials: "
                 + "; ".join(f"{c.tier} at φ̄ {c.phi:g} ({c.scene.partition(' | ')[0]}): {c.done}"
                             for c in sorted(short, key=_key)) + ".")
    else:
        L.append("Every cell has ≥ 20 done trials.")
    L.append("")
    return "\n".join(L)


def budget_table(cells: list[Cell]) -> list[str]:
    """Markdown lines: each tier's measured error budget and cost as its datasets carry it
    (``fidelity_budget``, from ``clog bench accuracy``), or what they say instead."""
    import json
    per_tier: dict = {}
    for c in sorted(cells, key=_key):
        per_tier.setdefault(c.tier, c.budget)
    if not per_tier:
        return []
    rows, cases = {}, []
    for tier, text in per_tier.items():
        try:
            b = json.loads(text)
        except (TypeError, ValueError):
            b = None
        rows[tier] = b if isinstance(b, dict) else text or "not stamped"
        if isinstance(b, dict):
            cases += [k for k in b.get("errors", {}) if k not in cases]
    L = ["## Measured error budget of the tiers", "",
         "From the datasets' `fidelity_budget` attribute (`clog bench accuracy`, "
         "`clogcampaign/data/fidelity_budget.json`; the units of each error are in that file; cost "
         "on the paper's test cell).", "",
         "| tier | " + " | ".join(cases) + " | s per LBM step | projected paper reference trial at this tier, h |",
         "|---|" + "---|" * (len(cases) + 2)]
    for tier, b in rows.items():
        if isinstance(b, dict):
            e = b.get("errors", {})
            L.append(f"| {tier} | " + " | ".join(f"{e[k]:.3g}" if k in e else "–" for k in cases)
                     + f" | {b.get('seconds_per_step', math.nan):.3g} | {b.get('projected_trial_hours', math.nan):.3g} |")
        else:
            L.append(f"| {tier} | " + " | ".join("–" for _ in cases) + f" | {b} | |")
    return L + [""]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m analysis.tiers", description=__doc__.splitlines()[0])
    ap.add_argument("paths", nargs="+", help="store directories (with dataset.nc) or dataset files")
    ap.add_argument("--doc", default=None, help="write the markdown page here (default: print it)")
    ap.add_argument("--note", default="", help="a paragraph added under the method (e.g. budget)")
    a = ap.parse_args(argv)
    try:
        dss = load(a.paths)
        cells = [c for ds in dss for c in cells_of(ds)]
    except (FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    write_page(render(cells, comparisons(cells), [str(p) for p in a.paths], a.note), a.doc)
    return 0


def write_page(text: str, doc: str | None) -> None:
    """A generated page to the file ``doc`` (UTF-8), or to stdout when none is given."""
    if doc:
        Path(doc).write_text(text, encoding="utf-8")
    else:
        print(text)


if __name__ == "__main__":
    raise SystemExit(main())
