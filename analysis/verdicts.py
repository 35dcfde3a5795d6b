"""Verdicts of the paper's claims (``clogcampaign.claims``) from collected campaign datasets.

For every claim and every campaign it reads that has a dataset, each rule is evaluated at its grid
point(s) from the trials with ``status == "done"`` (failed and pending trials are never outcomes):
P = N_clog / N_done with its Wilson 95 % interval, or φ̄5 with its bootstrap 95 % CI
(:func:`analysis.fit.fit_combination`), or the arch sizes of the clogs (``arch_n``, with the Wilson
interval of the listed sizes' share). A rule gives ``pass``, ``fail`` or ``undecided`` (fewer
trials than the rule's ``of`` and the outcome still open), or ``no_point`` (the dataset lacks the
point).

A reduced scene can only decide in the direction its reduction cannot fake
(:func:`scene_bias`): a smaller h/d or a shorter cell raises P, so it can confirm "no clogging" and
refute "clogging"; a shorter D̄ lowers P, so it can confirm "clogging" and refute "no clogging";
a trend rule (φ̄5 against another claim, w/d*) in a reduced scene is provisional. An outcome the
reduction could have produced reads ``not decided by this scene``.

The claim's verdict per campaign: ``not reproduced`` when a rule decisively fails, else
``not enough trials`` when a rule is undecided or has no point, else ``not decided by this scene``
when a reduction leaves a rule open, else ``reproduced`` (``… (provisional: reduced scene)`` for
a trend rule in a reduced scene). A claim none of whose campaigns has a dataset gets ``no data``.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np
import xarray as xr
from statsmodels.stats.proportion import proportion_confint

from .fit import fit_combination, grouped
from .pooling import pool_obstacle, scene_identity  # noqa: F401  (scene_identity: re-exported)

REPRODUCED = "reproduced"
NOT_REPRODUCED = "not reproduced"
NOT_ENOUGH = "not enough trials"
NOT_DECIDED = "not decided by this scene"
NO_DATA = "no data"

_DIFF = re.compile(r"([\w.]+)=(\S+) \(paper (\S+)\)")


@dataclass
class Bias:
    """How a scene departs from the paper's, and in which direction that moves P."""

    differs: list[str] = field(default_factory=list)
    raises: bool = False              # the reduction can only raise P
    lowers: bool = False              # the reduction can only lower P
    unknown: list[str] = field(default_factory=list)   # departures of no known direction

    @property
    def reduced(self) -> bool:
        return bool(self.differs)


def scene_bias(differs: str | list[str]) -> Bias:
    """The bias of a scene from its departures (``reduced_scene_differs`` of a dataset, or
    :func:`clogcampaign.spec.scene_differences` of a campaign)."""
    if isinstance(differs, str):
        items = [] if differs.startswith("none") or not differs.strip() else differs.split("; ")
    else:
        items = list(differs)
    b = Bias(differs=items)
    for it in items:
        m = _DIFF.match(it)
        try:
            key, mine, paper = m.group(1), float(m.group(2)), float(m.group(3))
        except (AttributeError, ValueError):
            b.unknown.append(it)
            continue
        if key in ("h_d", "l_d"):      # a smaller cell holds fewer particles per arch site: P up
            up = mine < paper
        elif key == "stop_D":          # a shorter horizon gives a clog less distance: P down
            up = mine > paper
        else:
            b.unknown.append(it)
            continue
        b.raises |= up
        b.lowers |= not up
    return b


@dataclass
class Outcome:
    result: str        # pass | fail | undecided | no_point
    ours: str          # our value(s) with interval, in words
    n: int = 0         # done trials read
    decisive: bool = True
    provisional: bool = False


@dataclass
class Row:
    claim: str
    title: str
    source: str
    paper_value: str
    campaign: str
    ours: str
    n: int
    tier: str
    scene: str
    reduced: bool
    verdict: str
    rules: list[str] = field(default_factory=list)


def wilson(c: int, n: int) -> tuple[float, float]:
    if n <= 0:
        return (math.nan, math.nan)
    lo, hi = proportion_confint(c, n, alpha=0.05, method="wilson")
    return float(lo), float(hi)


def _index(ds: xr.Dataset, name: str, value: float):
    """(dim, index) of coordinate ``name`` == value, or None when the dataset lacks it."""
    if name not in ds.coords:
        return None
    coord = ds[name]
    vals = np.atleast_1d(np.asarray(coord, dtype=float))
    hit = np.flatnonzero(np.isclose(vals, value, rtol=1e-9, atol=1e-12))
    if hit.size == 0:
        return None
    dim = coord.dims[0] if coord.dims else None
    return dim, int(hit[0])


def select(ds: xr.Dataset, at: dict) -> xr.Dataset | None:
    """The sub-dataset at ``at`` (coordinate values; every other non-trial dim must have one
    value), or None when a value is not in the dataset."""
    isel = {}
    for k, v in at.items():
        hit = _index(ds, k, float(v))
        if hit is None:
            return None
        dim, i = hit
        if dim is not None:
            if dim in isel and isel[dim] != i:
                return None
            isel[dim] = i
    sub = ds.isel(isel) if isel else ds
    return sub


def counts(sub: xr.Dataset) -> tuple[int, int]:
    """(clogged, done) over every trial of the sub-dataset."""
    status = np.asarray(sub["status"]).astype(str)
    done = status == "done"
    clog = np.asarray(sub["clogged"]).astype(bool) & done
    return int(clog.sum()), int(done.sum())


def realised(sub: xr.Dataset) -> str:
    """" (realised w/d 2.667, a/d 0.167)" where the tier's lattice resolves the selected point's
    test cell differently from its nominal w/d or the paper's a/d 0.1 (walls and ridges snap to
    nodes); "" otherwise or when the dataset carries no realised geometry."""
    w, a = sub.get("derived_w_d_effective"), sub.get("derived_a_d_effective")
    if w is None or a is None:
        return ""
    w = np.unique(np.asarray(w, dtype=float).ravel())
    a = np.unique(np.asarray(a, dtype=float).ravel())
    nominal = np.unique(np.asarray(sub["w_d"], dtype=float).ravel()) if "w_d" in sub.coords else w
    if w.size != 1 or a.size != 1 or nominal.size != 1:
        return ""
    if abs(w[0] - nominal[0]) < 1e-3 and abs(a[0] - 0.1) < 1e-3:
        return ""
    return f" (realised w/d {w[0]:.3f}, a/d {a[0]:.3f})"


def _where(at: dict) -> str:
    return ", ".join(f"{'φ̄' if k == 'phi' else k.replace('_', '/')} {v:g}" for k, v in at.items())


def _p_text(at, c, n) -> str:
    lo, hi = wilson(c, n)
    p = "–" if not n else f"{c / n:.2f} [{lo:.2f}, {hi:.2f}]"
    return f"{_where(at)}: {c}/{n}, P {p}"


def count_verdict(rule, c: int, d: int) -> str:
    """pass / fail / undecided of a count rule (at_least, none_of, P_below, P_at_least) from c
    clogged of d done trials."""
    kind = rule.kind()
    if kind == "at_least":
        k, n = rule.at_least, rule.of
        if d >= n:
            return "pass" if c * n >= k * d else "fail"
        return "pass" if c >= k else "fail" if c + (n - d) < k else "undecided"
    if kind == "none_of":
        return "fail" if c else "pass" if d >= rule.none_of else "undecided"
    if kind == "P_below":
        x, n = rule.P_below, rule.of
        if d >= n:
            return "pass" if c < x * d else "fail"
        return "fail" if c >= x * n else "pass" if c + (n - d) < x * n else "undecided"
    if kind == "P_at_least":
        return ("pass" if wilson(c, d)[1] >= rule.P_at_least else "fail") if d >= rule.of else "undecided"
    raise ValueError(f"not a count rule: {kind}")


def eval_count_rule(rule, ds: xr.Dataset) -> Outcome:
    """at_least, none_of, P_below, P_at_least at the rule's point."""
    sub = select(ds, rule.at)
    if sub is None:
        return Outcome("no_point", f"{_where(rule.at)}: not in this campaign")
    c, d = counts(sub)
    return Outcome(count_verdict(rule, c, d), _p_text(rule.at, c, d) + realised(sub), d)


def eval_pooled_count_rule(rule, named: list[tuple[str, xr.Dataset]]) -> Outcome:
    """A count rule over the trials of several campaigns at the rule's point, read as one sample
    when :func:`pool_obstacle` finds nothing that separates them."""
    parts = []
    for name, ds in named:
        sub = select(ds, rule.at)
        if sub is None:
            return Outcome("no_point", f"{_where(rule.at)}: not in {name}")
        parts.append((name, ds, sub))
    why = pool_obstacle(parts)
    if why is not None:
        return Outcome("no_point", f"not pooled: {why}")
    per = [(name, *counts(sub)) for name, _, sub in parts]
    c, d = sum(p[1] for p in per), sum(p[2] for p in per)
    ours = (_p_text(rule.at, c, d) + realised(parts[0][2]) + " ("
            + " + ".join(f"{cc}/{dd} {name}" for name, cc, dd in per) + ")")
    return Outcome(count_verdict(rule, c, d), ours, d)


def eval_w_star(rule, ds: xr.Dataset) -> Outcome:
    """The widest tested w/d with a clog at the rule's point, against the claimed w/d*."""
    if "w_d" not in ds.coords:
        return Outcome("no_point", "no w/d axis in this campaign")
    widths = sorted(float(w) for w in np.atleast_1d(np.asarray(ds["w_d"], dtype=float)))
    per = []
    for w in widths:
        sub = select(ds, dict(rule.at, w_d=w))
        if sub is None:
            return Outcome("no_point", f"{_where(rule.at)}: not in this campaign")
        per.append((w, *counts(sub)))
    n_done = sum(d for _, _, d in per)
    clogging = [w for w, c, _ in per if c]
    widest = max(clogging) if clogging else None
    ours = (f"widest clogging w/d {widest:g}" if widest is not None else "no tested w/d clogs") + \
        " (" + "; ".join(f"w/d {w:g}: {c}/{d}" for w, c, d in per) + ")"
    W = rule.w_star
    if not any(math.isclose(w, W) for w in widths) or not any(w > W + 1e-9 for w in widths):
        return Outcome("undecided", ours + f"; w/d {W:g} and a wider width must both be tested", n_done)
    at_w = next(p for p in per if math.isclose(p[0], W))
    wider = [p for p in per if p[0] > W + 1e-9]
    if any(c for _, c, _ in wider):
        res = "fail"
    elif at_w[1] and all(d >= rule.of for _, _, d in wider):
        res = "pass"
    elif at_w[2] >= rule.of and not at_w[1]:
        res = "fail"
    else:
        res = "undecided"
    return Outcome(res, ours, n_done)


def arch_sizes(sub: xr.Dataset) -> tuple[dict[int, int], int] | None:
    """({arch size n: clogs}, clogs not censused) over the done, clogged trials of ``sub``; n 0 is
    a clog whose census found no wall-to-wall set (docs/dataset.md ``arch_n``). None when the
    dataset carries no census."""
    if "arch_n" not in sub:
        return None
    done = np.asarray(sub["status"]).astype(str) == "done"
    clog = np.asarray(sub["clogged"]).astype(bool) & done
    n = np.asarray(sub["arch_n"]).astype(int)[clog]
    sizes, k = np.unique(n[n >= 0], return_counts=True)
    return {int(a): int(b) for a, b in zip(sizes, k)}, int((n < 0).sum())


def sizes_text(hist: dict[int, int], uncensused: int) -> str:
    parts = [f"n {a}: {b}" if a else f"no spanning set: {b}" for a, b in sorted(hist.items())]
    if uncensused:
        parts.append(f"not censused: {uncensused}")
    return ", ".join(parts) or "no clog"


def eval_arch_n(rule, ds: xr.Dataset) -> Outcome:
    """arch_n_in: the share of censused clogs at the rule's point whose arch size is listed."""
    sub = select(ds, rule.at)
    if sub is None:
        return Outcome("no_point", f"{_where(rule.at)}: not in this campaign")
    got = arch_sizes(sub)
    if got is None:
        return Outcome("no_point", f"{_where(rule.at)}: this dataset has no arch census")
    hist, uncensused = got
    total = sum(hist.values())
    inside = sum(b for a, b in hist.items() if a in rule.arch_n_in)
    lo, hi = wilson(inside, total)
    listed = "/".join(str(n) for n in rule.arch_n_in)
    share = "–" if not total else f"{inside / total:.2f} [{lo:.2f}, {hi:.2f}]"
    ours = f"{_where(rule.at)}: arch sizes {sizes_text(hist, uncensused)}; n in {{{listed}}}: " \
           f"{inside}/{total}, share {share}" + realised(sub)
    if total < rule.of:
        return Outcome("undecided", ours, total)
    return Outcome("pass" if inside >= rule.share * total else "fail", ours, total)


@dataclass
class Phi5:
    value: float      # NaN when censored
    lo: float
    hi: float
    censored: str
    complete: bool    # every φ̄ has at least the rule's trials
    n: int

    def text(self) -> str:
        if self.censored == "no_data":
            return "no finished trial"
        v = f"{self.value:.3f}" if math.isfinite(self.value) else f"none ({self.censored})"
        return f"φ̄5 {v} [{self.lo:.3f}, {self.hi:.3f}]"


def phi5_of(ds: xr.Dataset, at: dict, of: int, n_boot: int = 1000, seed: int = 0) -> Phi5 | None:
    """φ̄5 with its bootstrap 95 % CI (BCa) of the combination ``at`` (φ̄ is the fitted axis)."""
    sub = select(ds, {k: v for k, v in at.items() if k != "phi"})
    if sub is None:
        return None
    order = [d for d in sub["clogged"].dims if d not in ("phi", "trial")]
    for d in order:
        if sub.sizes[d] != 1:
            return None
    sub = sub.isel({d: 0 for d in order})
    status = np.asarray(sub["status"].transpose("phi", "trial")).astype(str)
    done = status == "done"
    clog = np.asarray(sub["clogged"].transpose("phi", "trial")).astype(bool)
    x, s, m = grouped(np.asarray(sub["phi"], dtype=float), clog, done)
    r = fit_combination(x, s, m, (0.05,), n_boot=n_boot, seed=np.random.default_rng(seed))
    complete = bool(done.sum(-1).min() >= of) if done.size else False
    return Phi5(float(r["phiP"][0]), float(r["lo"][0]), float(r["hi"][0]), r["censored"],
                complete, int(done.sum()))


def eval_phi5_above(rule, ds: xr.Dataset, ref_ds: xr.Dataset | None, n_boot=1000) -> Outcome:
    mine = phi5_of(ds, rule.at, rule.of, n_boot)
    if mine is None:
        return Outcome("no_point", f"{_where(rule.at)}: not in this campaign")
    if ref_ds is None:
        return Outcome("undecided", f"{mine.text()}; the compared claim {rule.phi5_above.claim!r} "
                                    "has no data", mine.n)
    ref = phi5_of(ref_ds, {}, rule.of, n_boot)
    if ref is None:
        return Outcome("undecided", f"{mine.text()}; the compared campaign has several scenes", mine.n)
    ours = f"{mine.text()} vs {rule.phi5_above.claim} {ref.text()}"
    if mine.censored == "no_data" or ref.censored == "no_data":
        return Outcome("undecided", ours, mine.n)
    v = mine.value if math.isfinite(mine.value) else mine.lo
    rv = ref.value if math.isfinite(ref.value) else ref.hi
    if rule.phi5_above.beyond_ci:
        ok = v > ref.hi and rv < mine.lo
    else:
        ok = v > rv
    if ok:
        res = "pass"
    else:
        res = "fail" if (mine.complete and ref.complete) else "undecided"
    return Outcome(res, ours, mine.n)


def decisive(outcome: Outcome, direction: str, bias: Bias) -> Outcome:
    """Mark whether a reduced scene can decide this outcome (module docstring)."""
    if not bias.reduced or outcome.result not in ("pass", "fail"):
        return outcome
    if bias.unknown or (bias.raises and bias.lowers):
        outcome.decisive = False
        return outcome
    if direction == "trend":
        outcome.provisional = True
        return outcome
    ok_pass, ok_fail = ((not bias.raises, not bias.lowers) if direction == "clogging"
                        else (not bias.lowers, not bias.raises))
    outcome.decisive = ok_pass if outcome.result == "pass" else ok_fail
    return outcome


def combine(outcomes: list[Outcome]) -> str:
    if any(o.result == "fail" and o.decisive for o in outcomes):
        v = NOT_REPRODUCED
    elif any(o.result in ("undecided", "no_point") for o in outcomes):
        v = NOT_ENOUGH
    elif any(not o.decisive for o in outcomes):
        v = NOT_DECIDED
    else:
        v = REPRODUCED
    if v in (REPRODUCED, NOT_REPRODUCED) and any(o.provisional for o in outcomes):
        v += " (provisional: reduced scene)"
    return v


def tier_text(ds: xr.Dataset) -> str:
    a = ds.attrs
    return (f"{a.get('fidelity', '?')} (d/δx {a.get('numerics_resolution', '?')}, "
            f"{str(a.get('numerics_collision', '?')).upper()} τ {a.get('numerics_tau', '?')}, "
            f"{a.get('numerics_precision', '?')})")


def _row(cl, rules, campaign: str, ds: xr.Dataset, bias: Bias, outs: list[Outcome]) -> Row:
    # rules that read the same point give the same reading: list it, and count its trials, once
    # (two rules at φ̄ 0.01 over one trial are n = 1, not 2)
    reading = {}
    for o in outs:
        reading.setdefault(o.ours, o.n)
    return Row(cl.id, cl.title, cl.paper.source, cl.paper.value, campaign,
               "; ".join(reading), sum(reading.values()), tier_text(ds),
               "; ".join(bias.differs) if bias.reduced else "paper scene", bias.reduced,
               combine(outs), [f"{r.kind()}: {o.result}" + ("" if o.decisive else " (not decisive here)")
                               for r, o in zip(rules, outs)])


def evaluate(claims, datasets: dict[str, xr.Dataset], n_boot: int = 1000) -> list[Row]:
    """One Row per (claim, campaign with a dataset), and one per pooled group of the claim with two
    or more datasets; one ``no data`` row for a claim without any."""
    rows: list[Row] = []
    def _reduced(ds):
        return scene_bias(str(ds.attrs.get("reduced_scene_differs", "none"))).reduced

    # the dataset a trend rule compares with: the claim's first full-scene one, else its first
    first = {cl.id: next((datasets[c] for c in cl.campaigns if c in datasets
                          and not _reduced(datasets[c])),
                         next((datasets[c] for c in cl.campaigns if c in datasets), None))
             for cl in claims.claims}
    for cl in claims.claims:
        have = [c for c in cl.campaigns if c in datasets]
        if not have:
            rows.append(Row(cl.id, cl.title, cl.paper.source, cl.paper.value,
                            ", ".join(cl.campaigns), "no dataset of " + ", ".join(cl.campaigns), 0,
                            "–", "–", False, NO_DATA))
            continue
        for name in have:
            ds = datasets[name]
            bias = scene_bias(str(ds.attrs.get("reduced_scene_differs", "none")))
            outs = []
            for rule in claims.rules[cl.id]:
                kind = rule.kind()
                if kind == "w_star":
                    o = eval_w_star(rule, ds)
                elif kind == "arch_n_in":
                    o = eval_arch_n(rule, ds)
                elif kind == "phi5_above":
                    ref = first.get(rule.phi5_above.claim)
                    o = eval_phi5_above(rule, ds, ref, n_boot)
                    if ref is not None and _reduced(ref) and o.result in ("pass", "fail"):
                        o.provisional = True     # compared with a reduced scene
                else:
                    o = eval_count_rule(rule, ds)
                outs.append(decisive(o, rule.direction, bias))
            rows.append(_row(cl, claims.rules[cl.id], name, ds, bias, outs))
        for group in cl.pooled:
            named = [(c, datasets[c]) for c in group if c in datasets]
            if len(named) < 2:
                continue
            ds = named[0][1]
            bias = scene_bias(str(ds.attrs.get("reduced_scene_differs", "none")))
            outs = [decisive(eval_pooled_count_rule(rule, named), rule.direction, bias)
                    for rule in claims.rules[cl.id]]
            rows.append(_row(cl, claims.rules[cl.id], " + ".join(c for c, _ in named) + " (pooled)",
                             ds, bias, outs))
    return rows
