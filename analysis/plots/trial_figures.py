"""Figures of the trials themselves: exit count against time and ⟨v⟩ against D̄ (figs 8, 9), and
P for other run lengths from the exponential time-to-clog model."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from .common import _combo_data, combo_label, full_index, titled


def _pick_phi(ds, idx):
    x, s, m = _combo_data(ds, idx)
    if not x.size:
        return 0
    j = int(np.argmin(np.abs(s / m - 0.5)))
    return int(np.flatnonzero(ds["phi"].values == x[j])[0])


def timeseries_figure(ds, idx: dict | None = None, phi_index: int | None = None, trials=None):
    """Figures 8 and 9: ⟨v⟩ against D̄ and cumulative exits against t for chosen trials.

    Defaults: the first combination, the φ̄ whose clog fraction is nearest 0.5, the first five trials.
    """
    idx = full_index(ds, idx)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    have = all(v in ds for v in ("ts_D", "ts_t", "ts_exits", "ts_v"))
    if not have:
        for a in (a1, a2):
            a.text(0.5, 0.5, "no ts_* time series in this dataset", ha="center", transform=a.transAxes)
        titled(fig, "Time series", ds.attrs)
        return fig
    j = _pick_phi(ds, idx) if phi_index is None else phi_index
    sub = ds.isel(idx).isel(phi=j) if idx else ds.isel(phi=j)
    trials = list(range(min(5, sub.sizes["trial"]))) if trials is None else list(trials)
    for t in trials:
        tr = sub.isel(trial=t)
        lab = f"trial {t}{' (clogged)' if bool(tr.clogged) else ''}"
        a1.plot(tr.ts_D.values, tr.ts_v.values, "-", lw=1, label=lab)
        a2.plot(tr.ts_t.values, tr.ts_exits.values, "-", lw=1, label=lab)
    a1.set_xlabel("D̄")
    a1.set_ylabel("⟨v⟩ (m s⁻¹)")
    a2.set_xlabel("t (s)")
    a2.set_ylabel("particle exits")
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    lab = combo_label(ds, idx)
    titled(fig, f"⟨v⟩ and exit count of trials at φ̄={float(ds.phi.values[j]):.3g}"
                f"{', ' + lab if idx else ''}", ds.attrs)
    fig.tight_layout()
    return fig


def survival_figure(ds, surv, idx: dict | None = None, factors=(0.5, 1.0, 2.0, 5.0)):
    """Exponential time-to-clog model: observed P at the stop against φ̄ and the model's P for
    runs of ``factors`` × the stop distance, with the constant-hazard test's p-value."""
    from ..survival import predict_probability

    idx = {k: v for k, v in full_index(ds, idx).items() if k in surv.dims}
    sv = surv.isel(idx) if idx else surv
    stop = float(surv.attrs.get("stop", 1.0))
    fig, ax = plt.subplots(figsize=(5.5, 4))
    phis = sv["phi"].values
    ax.plot(phis, sv.P_stop_obs.values, "o", color="k", label="observed at the stop")
    P = predict_probability(sv, [f * stop for f in factors], use="rate")
    for k, f in enumerate(factors):
        ax.plot(phis, P.isel(run_length=k).values, "-", lw=1.2,
                label=f"exponential model, run = {f:g} × stop")
    gp = float(sv.gof_p.values)
    ok = bool(sv.exponential_ok.values)
    ax.text(0.98, 0.02, f"constant-hazard test p = {gp:.3g} "
                        f"({'not rejected' if ok else 'REJECTED or untestable'})",
            transform=ax.transAxes, ha="right", fontsize=8, color="k" if ok else "firebrick")
    ax.set_xlabel("φ̄")
    ax.set_ylabel("P(clog within run)")
    ax.set_ylim(-0.05, 1.05)
    ax.legend(fontsize=7, loc="upper left")
    titled(ax, f"Time-to-clog model ({surv.attrs.get('clock', 'D')} clock), "
               f"{combo_label(surv, idx)}", ds.attrs)
    fig.tight_layout()
    return fig
