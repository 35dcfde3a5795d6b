"""The reference-case page: P(clog) at the paper's reference case per tier, the ablations against
their baselines, the exit-count histories and the stand-alone arch-hold study.

Input: a study file (``campaigns/reference-case/study.yaml``) naming the stores (each collected:
``DIR/dataset.nc``) and the comparisons, and optionally the JSON of ``clog verify --only dem
--json`` for the arch-hold records and that of ``tools/sharing_rule_forces.py --json`` for what
the sharing rules give a deposit's particles; the study's ``snapshots`` (particle series of
replayed trials, ``make reference-case-snapshots``) give the deposit figures. Output: ``docs/reference-case.md`` and its figures, every number
generated from those inputs. Counts, intervals and exact tests are :mod:`analysis.tiers`' (Wilson
95 % interval per cell; Fisher and Barnard exact tests and the Newcombe interval of a difference).

``python -m analysis.reference_case campaigns/reference-case/study.yaml --arch-json FILE
--doc docs/reference-case.md`` (``make reference-case-page`` collects the stores first).
A study file that does not validate is one line naming the field, exit 2, nothing written.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import textwrap
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from .sharing_rule import plot_rule_deposit, rule_force_rows
from .snapshots import snapshot_section
from .arch_hold import arch_hold_section
from .reference_pairs import _subset, paired_rows
from .study import Study, load_study, open_store, section_ds
from .tiers import Cell, cells_of, compare, fmt_number, lattice_geometry, write_page

SCENE_NOTE = ("Full paper scene (h/d 15, l/d 20, five ridge pairs, D̄ 200, d 5 µm, ρp/ρf 3.5, water) "
              "unless a row says otherwise.")


def _points(ds: xr.Dataset) -> list[dict]:
    """Each combination of the non-φ grid axes (the dims of ``clogged`` other than phi/trial)."""
    dims = [d for d in ds["clogged"].dims if d not in ("phi", "trial")]
    out = [{}]
    for d in dims:
        out = [dict(p, **{d: float(v)}) for p in out for v in np.asarray(ds[d]).ravel()]
    return out


def point_cells(ds: xr.Dataset, select: dict) -> list[Cell]:
    return cells_of(_subset(ds, select))


def final_exits(ds: xr.Dataset) -> np.ndarray:
    """Cumulative exits at the end of each done trial (last sample), flattened."""
    ex = np.asarray(ds["ts_exits"], dtype=float)
    status = np.asarray(ds["status"]).astype(str)
    last = np.where(np.isfinite(ex), ex, -np.inf).max(axis=-1)
    return last[status == "done"]



#: the two views of a trial's series: figure 9(c) (exits against time) and figure 8 (⟨v⟩ of the
#: moving particles against D̄): (dataset x, scale, label; dataset y, scale, label)
VIEWS = {"exits": ("ts_t", 1e3, "t (ms)", "ts_exits", 1.0, "cumulative exits"),
         "velocity": ("ts_D", 1.0, "D̄", "ts_v", 1.0, "⟨v⟩ of moving particles (m/s)"),
         "health": ("hs_t", 1e3, "t (ms)", "hs_rho_dev_max", 1.0, "max |ρ − 1| at a fluid node")}
#: views drawn on a logarithmic y axis
LOG_VIEWS = {"health"}
#: further quantities drawn in a view where the dataset has them (same colour): variable, label,
#: line style
SECOND = {"health": (("hs_rho_dev_free_max", "dotted: nodes no particle covers fully (B < 1)", ":"),
                     ("hs_rho_int_moving_max", "dashed: a moving particle's interior mean", "--"))}


def has_health(ds: xr.Dataset) -> bool:
    """Whether any trial of ``ds`` has a health series (docs/dataset.md ``hs_*``)."""
    return "hs_rho_dev_max" in ds and bool(np.isfinite(np.asarray(ds["hs_rho_dev_max"], float)).any())


def plot_series(ds: xr.Dataset, path: Path, title: str, view: str = "exits") -> None:
    """One series per done trial (and per failed one, dashed grey, up to its failure), one panel
    per grid point, in one of :data:`VIEWS`."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    xv, xs, xl, yv, ys, yl = VIEWS[view]
    pts = [(p, phi) for p in _points(ds) for phi in np.asarray(ds["phi"]).ravel()]
    n = len(pts)
    fig, axes = plt.subplots(1, n, figsize=(max(6.4, 4.2 * n), 3.6), squeeze=False)
    for ax, (p, phi) in zip(axes[0], pts):
        sub = _subset(ds, p).sel(phi=phi)
        x = np.asarray(sub[xv], dtype=float).reshape(-1, sub[xv].shape[-1])
        y = np.asarray(sub[yv], dtype=float).reshape(-1, sub[yv].shape[-1])
        cl = np.asarray(sub["clogged"]).astype(bool).ravel()
        st = np.asarray(sub["status"]).astype(str).ravel()
        for i in range(x.shape[0]):
            if st[i] == "failed":           # up to its failure: what led there, never an outcome
                ax.plot(x[i] * xs, y[i] * ys, color="0.45", lw=1.0, ls="--",
                        label="failed (numerical), up to the failure")
                continue
            if st[i] != "done":
                continue
            ax.plot(x[i] * xs, y[i] * ys, color="C3" if cl[i] else "C0", lw=1.2,
                    label="clogged" if cl[i] else "not clogged")
        for var, label, ls in SECOND.get(view, ()):
            if var not in sub:
                continue
            y2 = np.asarray(sub[var], dtype=float).reshape(-1, sub[var].shape[-1])
            for i in range(x.shape[0]):
                if st[i] in ("done", "failed") and np.isfinite(y2[i]).any():
                    ax.plot(x[i] * xs, y2[i] * ys, lw=1.0, ls=ls, label=label,
                            color="0.45" if st[i] == "failed" else "C3" if cl[i] else "C0")
        h, lab = ax.get_legend_handles_labels()
        if h:
            uniq = dict(zip(lab, h))
            ax.legend(uniq.values(), uniq.keys(), fontsize=8,
                      loc="upper left" if view == "exits" else "upper right")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        if view in LOG_VIEWS:
            ax.set_yscale("log")
        ax.set_title(", ".join(f"{k} {v:g}" for k, v in p.items()) + f", φ̄ {phi:g}", fontsize=9)
    fig.suptitle("\n".join(textwrap.wrap(title, 90)), fontsize=9)
    fig.text(0.01, 0.01, "generated by python -m analysis.reference_case", fontsize=6, color="0.4")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def failed_rows(ds: xr.Dataset) -> list[str]:
    """One line per failed trial: how far it ran (D̄, exits, not clogged by then) and its
    diagnosis, so a failure reads as what it is, not as a missing outcome."""
    status = np.asarray(ds["status"]).astype(str)
    if not (status == "failed").any():
        return []
    reason = np.asarray(ds["failure_reason"]).astype(str)
    d_end = np.asarray(ds["D_end"], float)
    ex = np.asarray(ds["ts_exits"], float)
    last = np.where(np.isfinite(ex), ex, -np.inf).max(axis=-1)
    dims = list(ds["status"].dims)
    L = ["", "Failed trials (not outcomes; how far each ran and its diagnosis):", ""]
    for ix in np.argwhere(status == "failed"):
        ix = tuple(int(i) for i in ix)
        e = f"{last[ix]:.0f} exits" if np.isfinite(last[ix]) else "no exit series"
        pos = dict(zip(dims, ix))
        at = ", ".join([f"{k} {float(ds[k].values[i]):g}" for k, i in pos.items()
                        if k not in ("trial", "phi") and ds.sizes[k] > 1]
                       + [f"φ̄ {float(ds['phi'].values[pos['phi']]):g}"])
        L.append(f"- {at}, trial {pos['trial']}: stopped at "
                 f"D̄ {d_end[ix]:.1f} after {e}, not clogged by then: {reason[ix]}")
    return L


def arch_timeline_rows(ds: xr.Dataset) -> list[str]:
    """Per grid point and φ̄, the arch timelines of its done trials (docs/dataset.md
    ``arches_*``), or [] when no trial recorded one."""
    if "arches_formed" not in ds:
        return []
    rows = []
    tot_ip, tot_b = 0, 0          # breaks in place / breaks, over the trials that record the mode
    for p in _points(ds):
        sub = _subset(ds, p)
        for phi in np.asarray(sub["phi"]).ravel():
            s = sub.sel(phi=phi)
            done = np.asarray(s["status"]).astype(str).ravel() == "done"
            f = np.asarray(s["arches_formed"]).ravel()
            ok = done & (f >= 0)
            if not ok.any():
                continue
            b = np.asarray(s["arches_broken"]).ravel()[ok]
            c = np.asarray(s["arches_broke_at_coulomb_limit"]).ravel()[ok]
            ip = (np.asarray(s["arches_broke_in_place"]).ravel()[ok] if "arches_broke_in_place" in s
                  else np.full(int(ok.sum()), -1))
            life = np.asarray(s["arch_lifetime_D_median"], dtype=float).ravel()[ok]
            d_end = np.asarray(s["D_end"], dtype=float).ravel()[ok]
            rate = ", ".join(f"{10.0 * n / de:.1f}" if de > 0 else "–" for n, de in zip(f[ok], d_end))
            cover = (np.asarray(s["arch_span_cover_max"], dtype=float).ravel()[ok]
                     if "arch_span_cover_max" in s else np.full(int(ok.sum()), np.nan))
            if "arches_standing_formed" in s:
                sf = np.asarray(s["arches_standing_formed"]).ravel()[ok]
                sx = np.asarray(s["arches_standing_failed"]).ravel()[ok]
                sl = np.asarray(s["arch_standing_lifetime_D_median"], dtype=float).ravel()[ok]
            else:
                sf = sx = np.full(int(ok.sum()), -1)
                sl = np.full(int(ok.sum()), np.nan)
            standing = ", ".join(f"{int(a)}/{int(b)} ({fmt_number(float(c))})" if a >= 0 else "not recorded"
                                 for a, b, c in zip(sf, sx, sl))
            tot_ip += int(ip[ip >= 0].sum())
            tot_b += int(b[ip >= 0].sum())
            rows.append(f"| {', '.join(f'{k} {v:g}' for k, v in p.items())} | {phi:g} | {int(ok.sum())} | "
                        f"{', '.join(str(int(x)) for x in f[ok])} | {', '.join(str(int(x)) for x in b)} | "
                        f"{', '.join(str(int(x)) for x in c)} | "
                        f"{', '.join(str(int(x)) if x >= 0 else 'not recorded' for x in ip)} | "
                        f"{', '.join(fmt_number(float(x)) for x in life)} | "
                        f"{', '.join(fmt_number(float(x)) if np.isfinite(x) else 'not recorded' for x in cover)} | "
                        f"{standing} | {rate} |")
    if not rows:
        return []
    return ["", "Arches during the trials (the arch timeline, every 0.25 d/⟨v⟩ and at the end: spanning sets of stationary "
            "particles, matched across observations; a break is *at the Coulomb limit* when a contact of "
            "the chain had |F_t| ≥ 0.99 μF_n when last seen; *in place* when every position its chain "
            "particles had when last seen was still occupied within 0.25 d: the arch stopped being a "
            "stationary wall-to-wall chain without a particle leaving, so it did not fail; *span "
            "covered*: the largest fraction of the spanwise period that the arches at one place "
            "(within 1 d in z) covered at one observation, 1 for a wall of arches across the span, "
            "0.13 for one particle; *standing*: arches that stand through in-place breaks until a "
            "particle moves away, formed / failed (median lifetime of the failed, D̄)). Per trial:", "",
            "| point | φ̄ | trials | arches formed | broken | broken at the Coulomb limit | broken in place | median lifetime (D̄) | span covered (max) | standing: formed / failed (median life) | formed per 10 D̄ (to the trial's end) |",
            "|---|---|---|---|---|---|---|---|---|---|---|"] + rows + ([
            "", f"Over the trials that record the break's mode: {tot_ip} of {tot_b} breaks were in place"
            + ("; those arches did not fail: their particles stayed put while the census lost them "
               "(a particle's speed above the stationary 1 % of ⟨v⟩ at the observation, or a contact "
               "gap above 0.05 d), so their lifetimes and counts above are lower and upper bounds." if tot_ip
               else ".")] if tot_b else [])


def glance_rows(study: Study, ds_of) -> list[str]:
    """The page's summary table: every section's P per point and φ̄ in one place (the numbers of
    the sections' own tables), so a reader sees the paper tier and the ablations side by side."""
    L = ["## At a glance", "",
         "Every section below in one row per point and φ̄: P = clogged / done with its Wilson 95 % "
         "interval, and D̄ at each clog. The differences each ablation makes, with their intervals "
         "and tests, are in *Ablations and comparisons*.", "",
         "| section | point | lattice geometry | φ̄ | clogged / done | P | Wilson 95 % | D̄ at clog |",
         "|---|---|---|---|---|---|---|---|"]
    for sec in study.sections:
        ds = section_ds(sec, ds_of)
        if ds is None:
            L.append(f"| {sec.title} | – | – | – | no data yet | | | |")
            continue
        for p in _points(ds):
            sub = _subset(ds, p)
            for c in cells_of(sub):
                if not c.done:
                    if c.failed:
                        L.append(f"| {sec.title} | {', '.join(f'{k} {v:g}' for k, v in p.items())} | "
                                 f"{lattice_geometry(sub) or 'not recorded'} | {c.phi:g} | "
                                 f"0 / 0 ({c.failed} failed) | | | |")
                    continue
                lo, hi = c.wilson()
                L.append(f"| {sec.title} | {', '.join(f'{k} {v:g}' for k, v in p.items())} | "
                         f"{lattice_geometry(sub) or 'not recorded'} | {c.phi:g} | {c.clogged} / {c.done} | "
                         f"{fmt_number(c.p)} | [{fmt_number(lo)}, {fmt_number(hi)}] | "
                         f"{', '.join(f'{x:.0f}' for x in c.d_clog) or '–'} |")
    return L + [""]


def comparison_results(study: Study, ds_of) -> list[tuple]:
    """(comparison, φ̄, baseline cell, variant cell, analysis.tiers comparison) per comparison of
    the study and φ̄ both sides ran; cells None when a side has no data, the comparison None
    when a side has no done trial."""
    out = []
    for cmp in study.comparisons:
        da, db = ds_of(cmp.a.store), ds_of(cmp.b.store)
        if da is None or db is None:
            out.append((cmp, None, None, None, None))
            continue
        ca = {c.phi: c for c in point_cells(da, cmp.a.select)}
        cb = {c.phi: c for c in point_cells(db, cmp.b.select)}
        for phi in sorted(set(ca) & set(cb)):
            a, b = ca[phi], cb[phi]
            out.append((cmp, phi, a, b, compare(a, b) if a.done and b.done else None))
    return out


def moves_p_items(study: Study, ds_of) -> list[str]:
    """What the comparisons say so far, computed, as a markdown list: those whose Newcombe 95 %
    interval of the difference in P excludes 0, those whose interval still contains 0 (with how
    far it reaches), and those without trials on both sides; [] without comparisons."""
    moved, open_, waiting = [], [], []
    for cmp, phi, a, b, k in comparison_results(study, ds_of):
        if k is None:
            waiting.append(cmp.label + ("" if phi is None else f" (φ̄ {phi:g})"))
            continue
        lo, hi = k.diff_ci
        where = "" if cmp.label.endswith(f"φ̄ {phi:g}") else f", φ̄ {phi:g}"
        line = (f"{cmp.label}{where}: {a.clogged}/{a.done} → {b.clogged}/{b.done}, "
                f"difference {k.diff:+.2f} [{lo:+.2f}, {hi:+.2f}]")
        (moved if lo > 0 or hi < 0 else open_).append(line)
    if not (moved or open_ or waiting):
        return []
    L = []
    for head, items in (("Moves P (the interval excludes 0)", moved or ["none yet"]),
                        ("Not excluded either way", open_),
                        ("Not enough trials on both sides", waiting)):
        if items:
            L.append(f"- **{head}:**")
            L += [f"  - {x}" for x in items]
    return L + [""]


def moves_p_rows(study: Study, ds_of) -> list[str]:
    """The page's section of :func:`moves_p_items`."""
    items = moves_p_items(study, ds_of)
    if not items:
        return []
    return ["## What moves P so far", "",
            "Computed from the comparisons below (Newcombe 95 % interval of P_variant − P_baseline); "
            "an interval that contains 0 does not exclude that the variant moves P by anything "
            "inside it.", ""] + items


def render(study: Study, root: Path, doc: Path, arch: list[dict] | None, sources: list[str],
           rule_forces: dict | None = None) -> str:
    now = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    figdir = doc.with_suffix("")
    figdir.mkdir(parents=True, exist_ok=True)
    L = [f"# {study.title}", "",
         f"Generated by `python -m analysis.reference_case` on {now} from "
         + ", ".join(f"`{s}`" for s in sources) + ". Do not edit by hand; regenerate with "
         "`make reference-case-page`.", ""]
    if study.intro:
        L += [study.intro.strip(), ""]
    L += [SCENE_NOTE, "",
          "P is clogged / done trials with its Wilson 95 % interval; failed trials (numerical failure, "
          "never an outcome) and pending trials are counted, not used. Exits: cumulative particle "
          "exits at the end of each done trial.", ""]
    cache: dict[str, xr.Dataset | None] = {}

    def ds_of(store):
        if store not in cache:
            cache[store] = open_store(root, store)
        return cache[store]

    L += glance_rows(study, ds_of)
    L += moves_p_rows(study, ds_of)
    for sec in study.sections:
        L += [f"## {sec.title}", "", f"Store `{sec.store}`."]
        if sec.note:
            L += ["", sec.note.strip()]
        ds = section_ds(sec, ds_of)
        if ds is None:
            L += ["", "No data yet (no collected dataset in the store).", ""]
            continue
        tier = ds.attrs.get("fidelity", "?")
        L += ["", f"Tier `{tier}`; campaign `{ds.attrs.get('campaign_name', '?')}`; collected by "
                  f"code `{ds.attrs.get('code_version', '?')}` (each trial's own code version is in "
                  "its record).", "",
              "| point | lattice geometry | φ̄ | clogged / done | failed | pending | P | Wilson 95 % | D̄ at clog | exits at end | median wall s |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
        for p in _points(ds):
            sub = _subset(ds, p)
            for c in cells_of(sub):
                lo, hi = c.wilson()
                ex = final_exits(sub.sel(phi=[c.phi]))
                L.append(f"| {', '.join(f'{k} {v:g}' for k, v in p.items())} | {lattice_geometry(sub) or 'not recorded'} | "
                         f"{c.phi:g} | {c.clogged} / {c.done} | {c.failed} | {c.pending} | {fmt_number(c.p)} | "
                         f"[{fmt_number(lo)}, {fmt_number(hi)}] | {', '.join(f'{x:.0f}' for x in c.d_clog) or '–'} | "
                         f"{', '.join(f'{x:.0f}' for x in ex) or '–'} | {fmt_number(c.wall_time, 0)} |")
        L += failed_rows(ds)
        L += arch_timeline_rows(ds)
        png = figdir / f"{Path(sec.store).name}-exits.png"
        vpng = figdir / f"{Path(sec.store).name}-velocity.png"
        if np.isin(np.asarray(ds["status"]).astype(str), ("done", "failed")).any():
            plot_series(ds, png, sec.title, "exits")
            plot_series(ds, vpng, sec.title, "velocity")
            L += ["", f"![Exit counts against time, {sec.title}]({figdir.name}/{png.name})", "",
                  "*Look at the slope: a clog flattens the curve to a constant (red); a gradual flattening "
                  "before it is the arch propagation the paper's figure 9(c) shows.*", "",
                  f"![Mean velocity of the moving particles against D̄, {sec.title}]({figdir.name}/{vpng.name})",
                  "", "*⟨v⟩ of the moving particles (figure 8's view): it falls as the channel fills, then "
                  "dips where local arches hold part of the suspension, and collapses at a clog.*"]
            if has_health(ds):
                hpng = figdir / f"{Path(sec.store).name}-health.png"
                plot_series(ds, hpng, sec.title, "health")
                L += ["", f"![Largest fluid density deviation against time, {sec.title}]"
                          f"({figdir.name}/{hpng.name})", "",
                      "*The trials' health series: the largest |ρ − 1| at a non-wall node at each full "
                      "health check; dotted, where recorded, the same without the nodes particles "
                      "cover fully, whose interior fluid the NEBB operator fills (docs/design.md "
                      "§8 item 13), which is what the check bounds at 0.8; dashed, where "
                      "recorded, the largest |ρ_int − 1| of a moving particle's interior mean "
                      "density, the excess such a particle drags the fluid with. A failure the series "
                      "approaches over many checks ran away; one it jumps to in its last row "
                      "spiked.*"]
        L.append("")
    if study.comparisons:
        L += ["## Ablations and comparisons", "",
              "Each variant against its baseline at the same φ̄: P_variant − P_baseline with its Newcombe "
              "95 % interval, Fisher's and Barnard's exact tests (two-sided). A difference whose interval "
              "contains 0 is not excluded, and neither is any difference inside the interval.", "",
              "| comparison | φ̄ | baseline k/n | variant k/n | difference | Newcombe 95 % | Fisher p | Barnard p |",
              "|---|---|---|---|---|---|---|---|"]
        for cmp, phi, a, b, k in comparison_results(study, ds_of):
            if a is None:
                L.append(f"| {cmp.label} | – | no data yet | | | | | |")
            elif k is None:
                L.append(f"| {cmp.label} | {phi:g} | {a.clogged}/{a.done} | {b.clogged}/{b.done} | "
                         "not enough trials | | | |")
            else:
                L.append(f"| {cmp.label} | {phi:g} | {a.clogged}/{a.done} | {b.clogged}/{b.done} | "
                         f"{k.diff:+.2f} | [{k.diff_ci[0]:+.2f}, {k.diff_ci[1]:+.2f}] | "
                         f"{k.p_fisher:.3g} | {k.p_barnard:.3g} |")
        L += paired_rows(study, ds_of, figdir)
        L.append("")
    if study.snapshots:
        L += snapshot_section(study.snapshots, root, figdir, ds_of)
    if rule_forces is not None:
        L += ["## What the sharing rules give a deposit's particles", ""] + rule_force_rows(rule_forces) + [""]
        png = figdir / "sharing-rule-deposit.png"
        if plot_rule_deposit(rule_forces, png):
            L += [f"![Where the paper's code's rule adds force]({figdir.name}/{png.name})", "",
                  "*Each particle coloured by how much more force the paper's code's rule gives it "
                  "than this solver's, in plan and side view; black edges mark the stationary "
                  "ones, grey the ridges. Look at the deposit against the ridges: the excess sits "
                  "where particles touch.*", ""]
    L += arch_hold_section(arch)
    L.append("")
    return "\n".join(L)


def _read_json(option: str, path: str | None):
    """The JSON at ``path`` (None when not given); ValueError naming ``option`` if unreadable."""
    if not path:
        return None
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise ValueError(f"{option}: {path}: not a readable JSON file ({exc})") from None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m analysis.reference_case",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("study", help="study file (campaigns/reference-case/study.yaml)")
    ap.add_argument("--root", default=".", help="directory the study's store paths are relative to")
    ap.add_argument("--arch-json", default=None, help="JSON of `clog verify --only dem --json`")
    ap.add_argument("--rule-json", default=None,
                    help="JSON of `tools/sharing_rule_forces.py --json` (optional section)")
    ap.add_argument("--doc", default=None, help="write the page here (default: print it)")
    a = ap.parse_args(argv)
    try:
        study = load_study(a.study)
        arch = _read_json("--arch-json", a.arch_json)
        rule_forces = _read_json("--rule-json", a.rule_json)
        doc = Path(a.doc) if a.doc else Path("reference-case.md")
        text = render(study, Path(a.root), doc, arch, [a.study] + [x for x in (a.arch_json, a.rule_json) if x],
                      rule_forces)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    write_page(text, a.doc)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
