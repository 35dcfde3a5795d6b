"""What a trial's deposit looks like where its exit rate dips: the moments picked from the particle
series that ``clog trial --particles FILE`` writes (:mod:`clogcampaign.particle_series`), and a
figure of the cell at each of them in plan and side view.

How the moments are picked is :data:`MOMENT_RULE` (the page prints it).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr
from pydantic import BaseModel, ConfigDict

from clogcampaign.particle_series import FORMAT

#: the moment rule's parameters (the defaults of :func:`dip_moments`): window of the exit rate,
#: separation of two dips and the settling D̄ (in transit times / D̄), the dip threshold, dips shown
WINDOW_D, SEP_D, SETTLE_D, THRESHOLD, N_DIPS = 5.0, 10.0, 20.0, 0.5, 3

#: how :func:`dip_moments` picks the moments, as the page states it
MOMENT_RULE = (
    f"the exit rate at a snapshot is the exits in a window of {WINDOW_D:g} transit times centred on "
    "it, per transit time, where one transit time is the median time the trial took per unit of D̄ "
    "while D̄ advanced (D̄ stands still while the suspension is arrested, t does not); it is read "
    f"against the trial's median rate after D̄ {SETTLE_D:g} (one passage through the cell, l/d 20). "
    f"A dip is a snapshot where that ratio is the lowest within ± {SEP_D:g} transit times and below "
    f"{THRESHOLD:g}; the deepest {N_DIPS} are shown (the lowest one where none is below "
    f"{THRESHOLD:g}), with the last snapshot: the clog, or the end of the run. A trial that ends "
    f"arrested is also shown where its final decline began (onset): the first snapshot from which "
    f"the ratio stays below {THRESHOLD:g} to the end, so a gradual arrest, whose deepest point is "
    "the end itself, still shows the deposit as the rate gave way; dips within the same separation "
    "of the onset or the end are not shown")


class SnapshotSpec(BaseModel):
    """A study file's ``snapshots`` entry: the replay of ``store``'s record of ``campaign``'s
    ``trial`` (at ``point``) whose particle series is ``file``."""
    model_config = ConfigDict(extra="forbid", frozen=True)
    title: str
    campaign: str
    store: str
    file: str
    point: list[str] = []
    trial: int = 0
    every: int = 1000
    note: str = ""


#: how the figure marks and names each kind of moment
MOMENT_COLOURS = {"dip": "tab:red", "onset": "tab:orange", "end": "0.5"}
MOMENT_NAMES = {"dip": "dip", "onset": "onset of the final decline", "end": "last snapshot"}


@dataclass(frozen=True)
class Moment:
    index: int          # snapshot index
    D: float
    t: float
    exits: int
    ratio: float        # exit rate / the trial's median rate (nan where undefined)
    kind: str           # "dip", "onset" (of the final decline) or "end"


def load_series(path) -> xr.Dataset:
    """The particle series at ``path``; ValueError naming it when it is not one."""
    try:
        ds = xr.load_dataset(path)
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: not a readable netCDF particle series ({exc})") from None
    if ds.attrs.get("format") != FORMAT:
        raise ValueError(f"{path}: not a particle series of `clog trial --particles` "
                         f"(format {ds.attrs.get('format')!r}, expected {FORMAT!r})")
    return ds


def transit_time(t, D) -> float:
    """τ_D: the median time per unit D̄ over the snapshot intervals where D̄ advanced."""
    dt, dD = np.diff(np.asarray(t, float)), np.diff(np.asarray(D, float))
    ok = dD > 1e-9
    if not ok.any():
        raise ValueError("D̄ never advances in this series: no transit time")
    return float(np.median(dt[ok] / dD[ok]))


def exit_rate_ratio(t, D, exits, window_d: float = WINDOW_D, settle_d: float = SETTLE_D) -> np.ndarray:
    """The exit rate at each snapshot (:data:`MOMENT_RULE`) over the median rate after ``settle_d``;
    nan before ``settle_d`` and where the median rate is 0."""
    t, D, e = (np.asarray(a, float) for a in (t, D, exits))
    tau = transit_time(t, D)
    half = 0.5 * window_d * tau
    lo, hi = np.clip(t - half, t[0], t[-1]), np.clip(t + half, t[0], t[-1])
    span = hi - lo
    rate = np.where(span > 0, (np.interp(hi, t, e) - np.interp(lo, t, e)) / np.where(span > 0, span, 1.0),
                    np.nan) * tau
    settled = D >= settle_d
    base = np.nanmedian(rate[settled]) if settled.any() else np.nan
    out = np.full_like(rate, np.nan)
    if np.isfinite(base) and base > 0:
        out[settled] = rate[settled] / base
    return out


def final_decline_onset(ratio, threshold: float = THRESHOLD) -> int | None:
    """The index of the first snapshot from which ``ratio`` (:func:`exit_rate_ratio`) stays below
    ``threshold`` to the last one: where a trial that ends arrested began its final decline.
    None when the last ratio is not below ``threshold`` (the trial did not end arrested) or when
    only the last snapshot is."""
    r = np.asarray(ratio, float)
    below = np.isfinite(r) & (r < threshold)
    if not len(r) or not below[-1]:
        return None
    above = np.flatnonzero(~below)
    i = int(above[-1]) + 1 if len(above) else int(np.flatnonzero(np.isfinite(r))[0])
    return i if i < len(r) - 1 else None


def dip_moments(t, D, exits, n: int = N_DIPS, window_d: float = WINDOW_D, sep_d: float = SEP_D,
                threshold: float = THRESHOLD, settle_d: float = SETTLE_D) -> list[Moment]:
    """The deepest ``n`` dips of the exit rate (:data:`MOMENT_RULE`), the onset of the final
    decline of a trial that ends arrested (:func:`final_decline_onset`) and the last snapshot, in
    time order. With no snapshot below ``threshold`` the lowest one is shown as the dip, so every
    figure has the moment the flow came closest to arrest."""
    t, D, e = (np.asarray(a, float) for a in (t, D, exits))
    r = exit_rate_ratio(t, D, e, window_d, settle_d)
    tau = transit_time(t, D)
    last = len(t) - 1
    onset = final_decline_onset(r, threshold)
    fixed = [last] + ([onset] if onset is not None else [])
    finite = np.flatnonzero(np.isfinite(r))
    cand = [i for i in finite if r[i] < threshold
            and r[i] <= np.nanmin(r[np.abs(t - t[i]) <= sep_d * tau])]
    if not cand and len(finite):
        cand = [int(finite[np.nanargmin(r[finite])])]
    chosen: list[int] = []
    for i in sorted(cand, key=lambda i: (r[i], t[i])):
        if len(chosen) >= n:
            break
        if all(abs(t[i] - t[j]) > sep_d * tau for j in chosen + fixed):
            chosen.append(int(i))
    kinds = {i: "dip" for i in chosen} | ({onset: "onset"} if onset is not None else {}) | {last: "end"}
    return [Moment(i, float(D[i]), float(t[i]), int(e[i]), float(r[i]), k) for i, k in sorted(kinds.items())]


def cell_in_d(ds: xr.Dataset) -> dict:
    """The cell of the series in units of d (analysis.plots.cell_views' ``cell``)."""
    d = float(ds.attrs["d"])
    return {"l_d": float(ds.attrs["l"]) / d, "h_d": float(ds.attrs["h"]) / d,
            "x_hi_d": float(ds.attrs["x_hi"]) / d,
            "ridges_d": (np.asarray(ds["ridge_box"].values, float) / d).tolist()}


def particles_at(ds: xr.Dataset, i: int):
    """(x, y, z) in d and the stationary mask of snapshot ``i``'s particles."""
    d = float(ds.attrs["d"])
    r = ds["radius"].values[i]
    live = np.isfinite(r)
    pos = ds["position"].values[i][live] / d
    speed = np.linalg.norm(ds["velocity"].values[i][live], axis=1)
    return pos[:, 0], pos[:, 1], pos[:, 2], speed < float(ds.attrs["v_stationary"])


def snapshot_figure(ds: xr.Dataset, path: Path, title: str, moments: list[Moment] | None = None,
                    source: str = "") -> list[Moment]:
    """The exit count against t with the moments marked, then the cell at each moment in plan
    and side view (stationary particles dark red, moving ones blue). Returns the moments."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from .plots.cell_views import draw_cell_views
    t, D, e = ds["t"].values, ds["D"].values, ds["exits"].values
    moments = dip_moments(t, D, e) if moments is None else moments
    cell = cell_in_d(ds)
    k = len(moments)
    fig = plt.figure(figsize=(10, 2.6 + 4.6 * k))
    gs = fig.add_gridspec(1 + 2 * k, 1, height_ratios=[9] + [cell["h_d"], 3.2] * k, hspace=0.35)
    ax = fig.add_subplot(gs[0])
    ax.plot(t, e, "-", color="0.2", lw=1.2)
    for m in moments:
        ax.axvline(m.t, color=MOMENT_COLOURS[m.kind], lw=0.8, ls="--")
        ax.annotate(f"D̄ {m.D:.0f}", (m.t, ax.get_ylim()[1]), fontsize=7, ha="center", va="bottom")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("particle exits")
    for j, m in enumerate(moments):
        top, side = fig.add_subplot(gs[1 + 2 * j]), fig.add_subplot(gs[2 + 2 * j])
        x, y, z, still = particles_at(ds, m.index)
        draw_cell_views(top, side, cell, x, y, z, colors=np.where(still, "#8b1a1a", "#4a7fb5"),
                        edges=np.where(still, "k", "none"))
        rate = "n/a" if not np.isfinite(m.ratio) else f"{m.ratio:.2f}× the median"
        top.set_title(f"{MOMENT_NAMES[m.kind]}: D̄ {m.D:.1f}, t {m.t * 1e3:.2f} ms, "
                      f"{m.exits} exits, exit rate {rate}; {len(z)} particles, {int(still.sum())} "
                      "stationary (dark red)", fontsize=8)
        top.set_ylabel("y / d")
        side.set_ylabel("x / d")
        if j == k - 1:
            side.set_xlabel("z / d (flow →)")
    fig.suptitle(title, fontsize=9)
    fig.text(0.01, 0.003, f"generated by python -m analysis.reference_case from {source or 'a particle series'} "
             f"({ds.attrs.get('command', 'clog trial --particles')}; code {ds.attrs.get('code_version', '?')})",
             fontsize=6, color="0.4")
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return moments


# -- the reference-case page's section ------------------------------------------------------------

def snapshot_command(entry) -> str:
    """The ``clog trial`` line that writes ``entry.file`` (a study file's ``snapshots`` entry)."""
    pts = " ".join(f"--point {p}" for p in entry.point)
    return (f"clog trial {entry.campaign} {pts + ' ' if pts else ''}--trial {entry.trial} "
            f"--every {entry.every} --particles {entry.file}")


def _record_outcome(ds_store, trial_id: str):
    """(clogged, D_clog, final exits) of the store's record with ``trial_id``, or None."""
    if ds_store is None or "trial_id" not in ds_store:
        return None
    ids = np.asarray(ds_store["trial_id"].values).astype(str)
    hit = np.argwhere(ids == trial_id)
    if not len(hit):
        return None
    ix = tuple(int(i) for i in hit[0])
    at = lambda v: np.asarray(ds_store[v].values)[ix]   # noqa: E731
    ex = np.asarray(ds_store["ts_exits"].values)[ix]
    ex = ex[np.isfinite(ex)]
    return bool(at("clogged")), float(at("D_clog")), int(ex[-1]) if len(ex) else None


def snapshot_section(entries, root: Path, figdir: Path, ds_of) -> list[str]:
    """The page's section: per entry its figure, its moments and whether the replay reproduced
    the store's record of the same trial (same seed, same code path, one thread)."""
    L = ["## What the deposit looks like where the exit rate dips", "",
         "Each figure is a replay of one recorded trial by `clog trial --particles` (same campaign, "
         "trial index and so seed), its particles saved every `every` LBM steps. The moments: "
         + MOMENT_RULE + ". Stationary (dark red): speed below the clog criterion's stationary speed "
         "(its v_stop_frac of ⟨v⟩, the census the arch timeline uses). "
         "For the fluid at the same moments in ParaView: the same command with `--vtk DIR "
         "--vtk-at-D` and the D̄ values of the table.", ""]
    for e in entries:
        L += [f"### {e.title}", "", f"`{snapshot_command(e)}`", ""]
        if e.note:
            L += [e.note.strip(), ""]
        path = root / e.file
        if not path.exists():
            L += ["Not generated yet (`make reference-case-snapshots` runs the command above).", ""]
            continue
        ds = load_series(path)
        png = figdir / f"snapshots-{Path(e.file).stem}.png"
        moments = snapshot_figure(ds, png, f"{e.title} — {ds.attrs.get('campaign', '?')} trial "
                                  f"{ds.attrs.get('trial', '?')} ({ds.attrs.get('point', '')})", source=e.file)
        rec = _record_outcome(ds_of(e.store), str(ds.attrs.get("trial_id", "")))
        clog_r = bool(int(ds.attrs.get("clogged", 0)))
        d_r = float(ds.attrs.get("D_clog", np.nan))
        replay = f"clogged at D̄ {d_r:.2f}" if clog_r else "did not clog"
        if rec is None:
            L.append(f"The replay {replay}; `{e.store}` has no record of trial id "
                     f"{str(ds.attrs.get('trial_id', '?'))[:12]}… to compare it with.")
        else:
            same = rec[0] == clog_r and (not clog_r or rec[1] == d_r)
            was = f"clogged at D̄ {rec[1]:.2f}" if rec[0] else f"did not clog ({rec[2]} exits)"
            L.append(f"The replay {replay}; the record in `{e.store}` {was}: "
                     + ("the same outcome, at the same D̄." if same else
                        "**a different outcome**: the replay is not the recorded trajectory."))
        L += ["", "| moment | D̄ | t (ms) | exits | exit rate / median | particles | stationary |",
              "|---|---|---|---|---|---|---|"]
        for m in moments:
            x, _, _, still = particles_at(ds, m.index)
            r = f"{m.ratio:.2f}" if np.isfinite(m.ratio) else "–"
            L.append(f"| {m.kind} | {m.D:.1f} | {m.t * 1e3:.2f} | {m.exits} | {r} | {len(x)} | {int(still.sum())} |")
        L += ["", f"![Deposit at the exit rate's dips, {e.title}]({figdir.name}/{png.name})", "",
              "*Top: the exit count against time, the moments dashed (red: a dip of the exit rate; "
              "orange: the onset of the final decline; grey: the last snapshot). Below, at each moment, the cell in plan (z–y, the span "
              "periodic) and side view (z–x, the recessed walls as lines, the ridges grey). Look "
              "at where the stationary particles are: upstream of the ridges, and whether they "
              "reach across the aperture.*", ""]
    return L


def main(argv=None) -> int:
    """``python -m analysis.snapshots STUDY [--all]``: the ``clog trial`` line of each of the
    study's snapshot entries whose file is missing (all with ``--all``), one per line, for
    ``make reference-case-snapshots`` to run."""
    import argparse
    import sys
    from .study import load_study
    ap = argparse.ArgumentParser(prog="python -m analysis.snapshots", description=main.__doc__.splitlines()[0])
    ap.add_argument("study")
    ap.add_argument("--all", action="store_true", help="also the entries whose file exists")
    ap.add_argument("--root", default=".", help="directory the entries' files are relative to")
    a = ap.parse_args(argv)
    try:
        study = load_study(a.study)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for e in study.snapshots:
        if a.all or not (Path(a.root) / e.file).exists():
            print(snapshot_command(e))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
