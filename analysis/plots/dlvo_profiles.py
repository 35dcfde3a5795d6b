"""DLVO force profiles (fig. 2) from ``solver.dlvo.force`` at table 1's Hamaker constants."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from .common import titled


TABLE1_A132 = (2e-21, 4.5e-21, 8.4e-21, 18.7e-21)
TABLE1_A131 = (2e-21, 10e-21)


def _hamakers(ds, name, default):
    for key in (f"derived_{name}", name):
        if key in ds.variables:
            v = np.unique(np.asarray(ds[key].values, float).ravel())
            v = v[np.isfinite(v) & (v > 0)]
            if v.size:
                return tuple(v[:6]), "campaign"
    return default, "table 1"


def dlvo_figure(ds, diameter: float | None = None):
    """Figure 2: F_e(ζ) for the campaign's A131/A132 (or table 1's), close and long range."""
    try:
        from solver.dlvo import force
    except Exception as exc:  # the solver module is another engineer's; degrade visibly
        fig, ax = plt.subplots(figsize=(6, 2.5))
        ax.axis("off")
        ax.text(0.5, 0.5, f"solver.dlvo not available ({type(exc).__name__}: {exc})",
                ha="center", va="center", wrap=True)
        titled(fig, "DLVO force profiles (figure 2)", ds.attrs)
        return fig
    if diameter is None:
        diameter = 5e-6
        for key in ("derived_d_si", "d"):
            if key in ds.variables:
                v = np.asarray(ds[key].values, float).ravel()
                v = v[np.isfinite(v)]
                if v.size and 1e-7 < v[0] < 1e-3:
                    diameter = float(v[0])
                    break
    a131, src1 = _hamakers(ds, "A131", TABLE1_A131)
    a132, src2 = _hamakers(ds, "A132", TABLE1_A132)
    fig, axs = plt.subplots(2, 2, figsize=(10, 7))
    ranges = (np.linspace(0.05e-9, 3e-9, 400), np.linspace(3e-9, 100e-9, 400))
    for col, (kind, hams, src, lab) in enumerate((("pair", a131, src1, "p–p, A₁₃₁"),
                                                   ("wall", a132, src2, "p–w, A₁₃₂"))):
        for row, zeta in enumerate(ranges):
            ax = axs[row, col]
            fmin = 0.0
            for A in hams:
                F = np.asarray(force(kind, zeta, float(A), diameter), float)
                ax.plot(zeta * 1e9, F * 1e9, label=f"{A:.3g} J")
                fmin = min(fmin, float(np.min(F[zeta > 8e-9], initial=0.0)))
            if row == 1 and fmin < 0:
                # zoom on the secondary minimum, as in figure 2(c,d)
                ax.set_ylim(1.6 * fmin * 1e9, -3.0 * fmin * 1e9)
            ax.axhline(0, color="k", lw=0.5)
            ax.set_xlabel("ζ (nm)")
            ax.set_ylabel("F_e (nN)")
            ax.set_title(f"{lab} ({src}), {'close' if row == 0 else 'long'} range", fontsize=9)
            ax.legend(fontsize=7)
    titled(fig, f"DLVO force profiles F_e(ζ), d = {diameter * 1e6:.3g} µm (figure 2)", ds.attrs)
    fig.tight_layout()
    return fig
