"""Plots of the coupled LBM–DEM verification records (solver/verification/coupled/), from the
records' ``details`` only (Record objects or their ``as_dict()`` form). matplotlib, Agg.

``plot_coupled(records, out_dir)`` writes one PNG per figure it recognises:
figure 3(a) trajectories, figure 3(b) F/F_St vs ζ/d with the (2.11) reference, figure 4 ζ/σ vs t,
figure 5 ζ/σ vs t per n_sub, figure 11 ⟨v⟩* vs F_a and vs d. Returns the written paths.
"""
from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SIGMA = 0.5e-9  # Stern layer thickness of table 1 (m), the unit of the ζ axes


def _get(rec, key):
    return rec[key] if isinstance(rec, dict) else getattr(rec, key)


def _save(fig, out_dir, name):
    p = os.path.join(out_dir, f"{name}.png")
    fig.tight_layout()
    fig.savefig(p, dpi=120)
    plt.close(fig)
    return p


def _fig3a(name, det, out_dir):
    fig, ax = plt.subplots(figsize=(5.0, 3.6))
    t = np.asarray(det["t_minus_tc_s"]) * 1e6
    ax.plot(t, det["x1_minus_xc_over_d"], label="sphere 1")
    ax.plot(t, det["x2_minus_xc_over_d"], label="sphere 2")
    ax.axvline(0.0, color="0.6", lw=0.5)
    ax.set_xlabel("t − t_c (µs)")
    ax.set_ylabel("(x − x_c)/d")
    ax.set_title(f"St_B = {det['St_B']:.3g}, max gap after contact {_get_value(det):.2g} d", fontsize=9)
    ax.legend(fontsize=8)
    return _save(fig, out_dir, name)


def _get_value(det):
    return det.get("_value", float("nan"))


def _fig3b(name, det, out_dir):
    fig, ax = plt.subplots(figsize=(5.0, 3.6))
    z = np.asarray(det["curve_zeta_over_d"])
    f = np.asarray(det["curve_F_over_FSt"])
    keep = z <= 1.5 * max(row["zeta_d"] for row in det["table"])  # drop the impulsive start
    z, f = z[keep], f[keep]
    ax.plot(z, f, lw=1, label="PSM (this solver)")
    zz = np.geomspace(max(z.min(), 1e-3), z.max(), 200)
    ref = 1.0 + 0.25 / (zz + det["eta_e_over_d"]) / det["F_St_over_unbounded"]
    ax.plot(zz, ref, "k--", lw=1, label=f"F_St + (2.11), η_e/d = {det['eta_e_over_d']:g}")
    for row in det["table"]:
        ax.plot(row["zeta_d"], row["F_over_FSt"], "o", ms=3, color="C3")
    ax.set_xscale("log")
    ax.set_xlabel("ζ / d")
    ax.set_ylabel("F / F_St")
    ax.legend(fontsize=8)
    return _save(fig, out_dir, name)


def _fig4(name, det, out_dir):
    fig, ax = plt.subplots(figsize=(5.0, 3.5))
    ax.plot(np.asarray(det["t_s"]) * 1e6, det["zeta_sigma"], lw=1, label="LBM–DEM")
    ax.axhline(0.66, color="k", ls="--", lw=0.8, label="0.66σ (paper)")
    ax.set_xlabel("t (µs)")
    ax.set_ylabel("ζ / σ")
    ax.legend(fontsize=8)
    return _save(fig, out_dir, name)


def _fig5(name, det, out_dir):
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    ref = str(det["n_ref"])
    for ns, tr in sorted(det["trajectories"].items(), key=lambda kv: int(kv[0])):
        ax.plot(np.asarray(tr["t_s"]) * 1e6, np.asarray(tr["zeta_m"]) / SIGMA,
                lw=2.0 if ns == ref else 1.0, color="k" if ns == ref else None,
                label=f"n_sub = {ns}")
    ax.axhline(0.0, color="0.6", lw=0.5)
    ax.set_xlabel("t (µs)")
    ax.set_ylabel("ζ / σ")
    ax.set_title(f"in fluid, Ad_w = {det['Ad_w']:g}: {det['reference_outcome']} "
                 f"(paper {det['paper_outcome']})", fontsize=9)
    ax.legend(fontsize=7)
    return _save(fig, out_dir, name)


def _fig11a(records, out_dir):
    recs = [r for r in records if str(_get(r, "name")).startswith("coupled_figure11a_linear")]
    if not recs:
        return []
    fig, ax = plt.subplots(figsize=(5.0, 3.6))
    for r in recs:
        det = _get(r, "details")
        fa = [row["F_a_N"] * 1e9 for row in det["rows"]]
        v = [row["v_star_m_s"] for row in det["rows"]]
        ax.plot(fa, v, "o-", label=f"w/d = {det['w_d']:g}")
    ax.set_xlabel("F_a,p-w (nN)")
    ax.set_ylabel("⟨v⟩* (m/s)")
    ax.legend(fontsize=8)
    return [_save(fig, out_dir, "coupled_figure11a")]


def _fig11b(name, det, out_dir):
    fig, ax = plt.subplots(figsize=(5.0, 3.6))
    ax.plot([row["d_m"] * 1e6 for row in det["rows"]], [row["v_star_m_s"] for row in det["rows"]], "o-")
    ax.set_xlabel("d (µm)")
    ax.set_ylabel("⟨v⟩* (m/s)")
    return _save(fig, out_dir, name)


def plot_coupled(records, out_dir) -> list[str]:
    """Write the PNGs of the coupled verification records to ``out_dir``; returns the paths."""
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    for rec in records:
        name = str(_get(rec, "name"))
        det = dict(_get(rec, "details"))
        det["_value"] = _get(rec, "value")
        if name.startswith("coupled_figure3a_rebound"):
            paths.append(_fig3a(name, det, out_dir))
        elif name.startswith("coupled_figure3b_") and name.endswith("_worst"):
            paths.append(_fig3b(name, det, out_dir))
        elif name.startswith("coupled_figure4_in_fluid"):
            paths.append(_fig4(name, det, out_dir))
        elif name.startswith("coupled_figure5_in_fluid_Ad"):
            paths.append(_fig5(name, det, out_dir))
        elif name == "coupled_figure11b_decreases_with_d":
            paths.append(_fig11b(name, det, out_dir))
    paths += _fig11a(records, out_dir)
    return paths
