"""Shared by the campaign figures: axis labels and colours, the provenance tag every title ends
with, the grid combinations of a fit and their labels, the fitted (4.1) curve, the φ̄ flags and
the φ̄ window of a plot."""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..fit import grouped, other_dims
from ..phi_range import PHI_PHYSICAL, phi_flags


AXIS_LABELS = {"w_d": "w/d", "St": "St", "Ad_w": "Ad_w", "Ad_p": "Ad_p", "mu": "μ", "phi": "φ̄",
               "G": "G (Pa m⁻¹)", "A132": "A₁₃₂ (J)", "A131": "A₁₃₁ (J)", "d": "d (m)"}
LIGHT = "#9ecae1"
DARK = "#3182bd"


def provenance_tag(attrs) -> str:
    """"SYNTHETIC data; fidelity: screening (not paper); reduced scene (not the paper's)" etc.;
    "" only for real runs at the paper tier in the paper's full scene."""
    parts = []
    if str(attrs.get("synthetic", "no")).lower() == "yes":
        parts.append("SYNTHETIC data")
    fid = str(attrs.get("fidelity", "unknown"))
    if fid != "paper" and not (parts and fid == "synthetic"):
        parts.append(f"fidelity: {fid} (not paper)")
    if str(attrs.get("reduced_scene", "no")).lower() != "no":
        parts.append("reduced scene (not the paper's)")
    return "; ".join(parts)


def titled(fig_or_ax, title, attrs):
    tag = provenance_tag(attrs)
    full = f"{title}\n[{tag}]" if tag else title
    if hasattr(fig_or_ax, "suptitle"):
        fig_or_ax.suptitle(full, fontsize=10)
    else:
        fig_or_ax.set_title(full, fontsize=9)
    return full


def axes_of(fits: xr.Dataset) -> list[str]:
    """Names of the non-φ̄ axes in a fits dataset: 1-D coords on a fits dim of length > 1."""
    out = []
    for name, c in fits.coords.items():
        if c.ndim == 1 and c.dims[0] in fits.dims and fits.sizes[c.dims[0]] > 1 \
                and np.issubdtype(c.dtype, np.number) and name not in out:
            out.append(name)
    return out


def combo_label(fits: xr.Dataset, idx: dict) -> str:
    parts = []
    for name, c in fits.coords.items():
        if c.ndim == 1 and c.dims[0] in idx and np.issubdtype(c.dtype, np.number):
            parts.append(f"{AXIS_LABELS.get(name, name)}={float(c.values[idx[c.dims[0]]]):.3g}")
    return ", ".join(parts) if parts else "all trials"


def full_index(ds, idx=None) -> dict:
    """``idx`` completed with index 0 on every non-φ̄ grid dim it leaves out."""
    out = {d: 0 for d in other_dims(ds)}
    out.update(idx or {})
    return out


def _combo_data(ds, idx):
    idx = full_index(ds, idx)
    sub = ds.isel(idx) if idx else ds
    done = (sub["status"] == "done").transpose("phi", "trial").values
    clog = sub["clogged"].transpose("phi", "trial").values.astype(bool)
    return grouped(ds["phi"].values, clog, done)


def _curve(b0, b1, phis):
    return 1.0 / (1.0 + np.exp(-(b0 + b1 * phis)))


def flags_of(f, v):
    """The ``<v>_flag`` labels of a fits (sub)dataset, computed from the values for older fits."""
    if v + "_flag" in f:
        return np.asarray(f[v + "_flag"].values).astype(str)
    return phi_flags(f[v].values, f["phi_min_tested"].values, f["phi_max_tested"].values)


def _phi_window(x=()):
    """x-limits of a φ̄ axis: the physical range (and the tested values), never the fit's tails."""
    x = np.asarray(x, float)
    lo = min(PHI_PHYSICAL[0], float(np.nanmin(x))) if x.size else PHI_PHYSICAL[0]
    hi = max(PHI_PHYSICAL[1], float(np.nanmax(x))) if x.size else PHI_PHYSICAL[1]
    pad = 0.02 * (hi - lo)
    return lo - pad, hi + pad
