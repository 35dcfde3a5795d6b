"""Per-combination logistic fits of ``clogged`` on φ̄ (paper §4, eq. 4.1 with X1 = φ̄).

:func:`fit_dataset` takes a campaign dataset (docs/dataset.md) and, for every combination of the
non-φ̄ grid dimensions, fits ln(P/(1−P)) = β0 + β1 φ̄ to the trials with ``status == "done"``
(failed and pending trials are excluded and counted), and returns φ̄_P = (logit P − β0)/β1 with
bootstrap 95 % CIs (Appendix resampling; :mod:`analysis.bootstrap`).

How each combination is labelled (variables ``separation``, ``method``, ``censored``):

* ``separation = "none"`` — 0s and 1s overlap in φ̄: the MLE exists; it is computed with
  statsmodels' binomial GLM (``method = "mle"``).
* ``separation = "quasi-complete"`` or ``"complete"`` — a φ̄ threshold splits the outcomes
  (ties at one φ̄ for quasi-complete). The MLE does not exist (β1 → ∞; statsmodels only warns),
  so Firth's penalised likelihood is used (``method = "firth"``): finite, and shrunk towards a
  less steep curve. φ̄_P is then a model-based value *inside a separated data set*. Its
  bootstrap CI understates the uncertainty (every resample is separated at the same gap, so the
  spread reflects only the penalty): what the data do say is the gap
  ``separation_gap_lo`` … ``separation_gap_hi`` (largest φ̄ with a non-clog, smallest φ̄ with a
  clog), within which P rises from 0 to 1 at the tested resolution.
* ``censored = "no_clog"`` — not one trial clogged. There is no curve and no point value:
  ``phi5``/``phi95`` are NaN and the 95 % CI is the open bound (max tested φ̄, +∞): φ̄5 and φ̄95
  are above the largest tested φ̄ (as "no φ̄95 value" in figure 13).
* ``censored = "all_clogged"`` — every trial clogged: NaN point values, CI (−∞, min tested φ̄).
* ``censored = "no_data"`` (no finished trial) or ``"one_phi"`` (finished trials at only one φ̄
  and mixed outcomes: the slope is not identifiable): all NaN.
* ``phi5_extrapolated`` etc.: the point value lies outside the tested φ̄ range.
* ``phi5_flag``, ``phi5_lo_flag``, ``phi5_hi_flag`` etc.: where each estimate and CI end lies —
  ``tested``, ``extrapolated`` (outside the tested φ̄, inside the physical [0, 0.36]),
  ``censored`` (beyond [0, 0.36]: the variable holds the bound, read "≤ 0" or "≥ 0.36"; the
  number the fit gave is in ``phi5_unclipped`` etc.), ``unbounded`` (±inf) or ``none``. Only
  ``tested`` values are drawn as estimates in the figures.
* ``beta1_nonpositive``: the fitted P does not increase with φ̄ (β1 ≤ 0) — then φ̄5 > φ̄95, or
  both are ±inf when β1 = 0 exactly (no φ̄ dependence in the data); read as "no clogging trend".

CI method (``ci``): the Appendix's resampling (trials drawn with replacement, same size, refit)
with either the plain percentile interval (``ci="percentile"``, the paper's) or, by default, the
bias-corrected and accelerated percentile interval (``ci="bca"``, Efron 1987) on the same
resamples. Measured on synthetic truth (10 φ̄ × 10 trials, 1000 resamples): in 200 campaigns
(the coverage test, tests/test_analysis_fit.py) the plain percentile 95 % interval covered the
true φ̄5 in 87.5 % of campaigns, BCa in 92.5 %; in another 400 campaigns the percentile interval
covered φ̄5 in 88.5 % and φ̄95 in 90.5 %, BCa in 93.0 % and 92.5 % — hence the default.

Bootstrap CI ends may be ±∞ when more than 2.5 % of resamples have no clog / only clogs — an
honest "unbounded" rather than a made-up number.

The covariate is the grid coordinate ``phi`` (default) or the per-trial ``phi_achieved``.
Random streams: combination i (C order over the non-φ̄ dims) uses
``numpy.random.default_rng([seed, i])``, so results are reproducible and independent of order.
"""
from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .bootstrap import bootstrap_phi, estimator, phi_at
from .phi_range import PHI_PHYSICAL, censor, phi_flags
from .state import state_attrs
from .logistic import SEP_COMPLETE, SEP_CONSTANT, SEP_LABELS, SEP_NONE, SEP_QUASI, separation_1d

__all__ = ["fit_dataset", "fit_combination", "prob_name", "grouped", "other_dims", "fits_to_frame"]


def prob_name(p: float) -> str:
    """Variable name for φ̄ at probability p: 0.05 → ``phi5``, 0.95 → ``phi95``, 0.025 → ``phi2_5``."""
    pct = 100.0 * float(p)
    txt = f"{pct:.10g}".replace(".", "_")
    return f"phi{txt}"


def other_dims(ds: xr.Dataset) -> list[str]:
    """The non-φ̄ grid dimensions of ``clogged`` (everything but ``phi`` and ``trial``)."""
    return [d for d in ds["clogged"].dims if d not in ("phi", "trial")]


def grouped(phi, clogged, done, phi_trial=None):
    """Group one combination's trials: returns (x, s, m) over distinct covariate values.

    ``phi``: (nphi,); ``clogged``, ``done``: (nphi, ntrial). With ``phi_trial`` (nphi, ntrial),
    each done trial is grouped by its own value (e.g. ``phi_achieved``).
    """
    clogged = np.asarray(clogged, bool) & np.asarray(done, bool)
    done = np.asarray(done, bool)
    if phi_trial is None:
        x = np.asarray(phi, float)
        s = clogged.sum(-1).astype(float)
        m = done.sum(-1).astype(float)
    else:
        xt = np.asarray(phi_trial, float)[done & np.isfinite(np.asarray(phi_trial, float))]
        yt = clogged[done & np.isfinite(np.asarray(phi_trial, float))]
        x, inv = np.unique(xt, return_inverse=True)
        s = np.bincount(inv, weights=yt.astype(float), minlength=x.size)
        m = np.bincount(inv, minlength=x.size).astype(float)
    keep = m > 0
    return x[keep], s[keep], m[keep]


def _glm_mle(x, s, m):
    """Point MLE with statsmodels' binomial GLM (the reference implementation)."""
    import statsmodels.api as sm

    X = np.column_stack([np.ones_like(x), x])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = sm.GLM(np.column_stack([s, m - s]), X, family=sm.families.Binomial()).fit()
    return np.asarray(res.params, float), bool(res.converged)


def fit_combination(x, s, m, probabilities=(0.05, 0.95), n_boot=1000, seed=0, method="auto",
                    level=0.95, ci="bca"):
    """Fit one combination's grouped data. Returns a dict of scalars / (nP,) arrays."""
    probabilities = np.atleast_1d(np.asarray(probabilities, float))
    nP = probabilities.size
    x, s, m = (np.asarray(v, float) for v in (x, s, m))
    out = {"beta0": np.nan, "beta1": np.nan, "phiP": np.full(nP, np.nan),
           "lo": np.full(nP, np.nan), "hi": np.full(nP, np.nan), "separation": "none",
           "method": "none", "censored": "none", "n_trials": int(m.sum()), "n_clogged": int(s.sum()),
           "phi_min": float(x.min()) if x.size else np.nan,
           "phi_max": float(x.max()) if x.size else np.nan,
           "boot_frac_separated": np.nan, "boot_frac_constant": np.nan, "boot_frac_failed": np.nan,
           "converged": False, "gap_lo": np.nan, "gap_hi": np.nan}
    if m.sum() == 0:
        out["censored"] = "no_data"
        out["separation"] = "n/a"
        return out
    sep = int(separation_1d(x, s, m)[0])
    out["separation"] = SEP_LABELS[sep]
    if sep in (SEP_QUASI, SEP_COMPLETE):
        out["gap_lo"] = float(x[(m - s) > 0].max())
        out["gap_hi"] = float(x[s > 0].min())
    if sep == SEP_CONSTANT:
        if s.sum() == 0:
            out["censored"] = "no_clog"
            out["lo"][:] = out["phi_max"]
            out["hi"][:] = np.inf
        else:
            out["censored"] = "all_clogged"
            out["lo"][:] = -np.inf
            out["hi"][:] = out["phi_min"]
        return out
    if x.size < 2:
        out["censored"] = "one_phi"
        return out
    if sep == SEP_NONE and method in ("auto", "mle"):
        beta, conv = _glm_mle(x, s, m)
        out["method"] = "mle"
    elif method == "mle":
        # separated and the caller insists on the MLE: it does not exist
        out["method"] = "mle-nonexistent"
        return out
    else:
        b, _, _, ok = estimator(x, s[None], m[None], method="firth")
        beta, conv = b[0], bool(ok[0])
        out["method"] = "firth"
    out["beta0"], out["beta1"] = float(beta[0]), float(beta[1])
    out["converged"] = conv
    out["phiP"] = phi_at(beta, probabilities)[0]
    if n_boot > 0:
        bt = bootstrap_phi(x, s, m, probabilities, n_boot=n_boot, seed=seed, method=method,
                           level=level, ci=ci)
        out["lo"], out["hi"] = bt["lo"], bt["hi"]
        out["boot_frac_separated"] = bt["frac_separated"]
        out["boot_frac_constant"] = bt["frac_constant"]
        out["boot_frac_failed"] = bt["frac_failed"]
    return out


_VAR_ATTRS = {
    "beta0": ("log-odds intercept β0 of (4.1)", "1"),
    "beta1": ("log-odds slope β1 on φ̄ of (4.1)", "1"),
    "separation": ("separation of the 0/1 outcomes in φ̄: none, quasi-complete, complete, "
                   "constant-outcome, n/a", ""),
    "method": ("estimator used: mle (statsmodels GLM), firth (penalised likelihood, used under "
               "separation), none (censored)", ""),
    "censored": ("none; no_clog (φ̄_P > max tested, CI = (max tested, inf)); all_clogged "
                 "(φ̄_P < min tested, CI = (-inf, min tested)); no_data; one_phi", ""),
    "n_trials": ("finished trials used in the fit", "1"),
    "n_clogged": ("finished trials that clogged", "1"),
    "n_failed": ("trials with status failed (excluded)", "1"),
    "n_pending": ("trials with status pending (excluded)", "1"),
    "phi_min_tested": ("smallest φ̄ with a finished trial", "1"),
    "phi_max_tested": ("largest φ̄ with a finished trial", "1"),
    "converged": ("point fit converged", ""),
    "separation_gap_lo": ("separated: largest φ̄ with a non-clogged trial", "1"),
    "separation_gap_hi": ("separated: smallest φ̄ with a clogged trial", "1"),
    "boot_frac_separated": ("fraction of bootstrap resamples that were separated (Firth-fitted "
                            "under method=auto)", "1"),
    "boot_frac_constant": ("fraction of bootstrap resamples with a constant outcome (φ̄_P = ±inf)",
                           "1"),
    "boot_frac_failed": ("fraction of bootstrap resamples whose fit failed (dropped)", "1"),
}


def fit_dataset(ds: xr.Dataset, probabilities=(0.05, 0.95), n_boot=1000, seed=0, *,
                method="auto", covariate="phi", level=0.95, ci="bca") -> xr.Dataset:
    """Fit every non-φ̄ combination of a campaign dataset; see the module docstring for labels.

    Returns a Dataset over the non-φ̄ grid dims with ``phi5``, ``phi95`` (one per P asked,
    named by :func:`prob_name`), ``<name>_lo``/``<name>_hi`` (95 % CI), ``<name>_extrapolated``,
    ``beta0``, ``beta1``, ``separation``, ``method``, ``censored``, ``n_trials``, ``n_clogged``,
    ``n_failed``, ``n_pending``, ``phi_min_tested``, ``phi_max_tested``, bootstrap diagnostics,
    and the input's attrs plus the analysis settings.
    """
    if "clogged" not in ds or "phi" not in ds["clogged"].dims:
        raise ValueError("dataset has no clogged(…, phi, trial) variable (see docs/dataset.md)")
    probabilities = tuple(float(p) for p in np.atleast_1d(probabilities))
    for p in probabilities:
        if not 0.0 < p < 1.0:
            raise ValueError(f"probabilities must lie in (0, 1), got {p}")
    dims = other_dims(ds)
    order = dims + ["phi", "trial"]
    clog = ds["clogged"].transpose(*order).values.astype(bool)
    status = ds["status"].transpose(*order).values.astype(str) if "status" in ds else \
        np.full(clog.shape, "done")
    done = status == "done"
    failed = status == "failed"
    pending = status == "pending"
    phi = ds["phi"].values.astype(float)
    if covariate == "phi":
        ptrial = None
    elif covariate == "phi_achieved":
        ptrial = ds["phi_achieved"].transpose(*order).values.astype(float)
    else:
        raise ValueError("covariate must be 'phi' or 'phi_achieved'")
    shape = clog.shape[:-2]
    names = [prob_name(p) for p in probabilities]
    nP = len(probabilities)
    num = {k: np.full(shape, np.nan) for k in ("beta0", "beta1", "phi_min_tested", "phi_max_tested",
                                               "boot_frac_separated", "boot_frac_constant",
                                               "boot_frac_failed", "separation_gap_lo",
                                               "separation_gap_hi")}
    ints = {k: np.zeros(shape, np.int64) for k in ("n_trials", "n_clogged", "n_failed", "n_pending")}
    strs = {k: np.empty(shape, object) for k in ("separation", "method", "censored")}
    conv = np.zeros(shape, bool)
    ph = np.full(shape + (nP,), np.nan)
    lo = np.full(shape + (nP,), np.nan)
    hi = np.full(shape + (nP,), np.nan)
    for flat, idx in enumerate(np.ndindex(*shape)):
        x, s, m = grouped(phi, clog[idx], done[idx], None if ptrial is None else ptrial[idx])
        r = fit_combination(x, s, m, probabilities, n_boot=n_boot,
                            seed=np.random.default_rng([int(seed), flat]), method=method,
                            level=level, ci=ci)
        num["beta0"][idx], num["beta1"][idx] = r["beta0"], r["beta1"]
        num["phi_min_tested"][idx], num["phi_max_tested"][idx] = r["phi_min"], r["phi_max"]
        for k in ("boot_frac_separated", "boot_frac_constant", "boot_frac_failed"):
            num[k][idx] = r[k]
        num["separation_gap_lo"][idx], num["separation_gap_hi"][idx] = r["gap_lo"], r["gap_hi"]
        ints["n_trials"][idx] = r["n_trials"]
        ints["n_clogged"][idx] = r["n_clogged"]
        ints["n_failed"][idx] = int(failed[idx].sum())
        ints["n_pending"][idx] = int(pending[idx].sum())
        for k in strs:
            strs[k][idx] = r[k]
        conv[idx] = r["converged"]
        ph[idx], lo[idx], hi[idx] = r["phiP"], r["lo"], r["hi"]

    coords = {}
    for name, c in ds.coords.items():
        if name in ("phi", "trial", "sample"):
            continue
        if set(c.dims) <= set(dims):
            coords[name] = c
    out = xr.Dataset(coords=coords)
    for k, v in num.items():
        out[k] = (dims, v)
    for k, v in ints.items():
        out[k] = (dims, v)
    for k, v in strs.items():
        out[k] = (dims, v.astype(str))
    out["converged"] = (dims, conv)
    with np.errstate(invalid="ignore"):
        out["beta1_nonpositive"] = (dims, num["beta1"] <= 0)
    out["beta1_nonpositive"].attrs = {"long_name": "fitted P does not increase with φ̄ (β1 ≤ 0)",
                                      "units": ""}
    for j, (p, nm) in enumerate(zip(probabilities, names)):
        what = {"": f"φ̄ at which P(clog) = {p:g} from the fitted (4.1)",
                "_lo": f"lower end of the {100 * level:g} % {ci} bootstrap CI of {nm}",
                "_hi": f"upper end of the {100 * level:g} % {ci} bootstrap CI of {nm}"}
        for suffix, raw in (("", ph[..., j]), ("_lo", lo[..., j]), ("_hi", hi[..., j])):
            v = nm + suffix
            flags = phi_flags(raw, num["phi_min_tested"], num["phi_max_tested"])
            out[v] = (dims, censor(raw))
            out[v].attrs = {"long_name": what[suffix] + " (clipped to the physical "
                            f"[{PHI_PHYSICAL[0]:g}, {PHI_PHYSICAL[1]:g}]; ±inf = unbounded; "
                            f"see {v}_flag)", "units": "1"}
            if suffix == "":
                out[v].attrs["probability"] = p
            out[v + "_flag"] = (dims, flags)
            out[v + "_flag"].attrs = {
                "long_name": f"where {v} lies: tested (within the tested φ̄), extrapolated "
                             "(outside the tested φ̄, inside the physical range), censored "
                             f"(beyond [{PHI_PHYSICAL[0]:g}, {PHI_PHYSICAL[1]:g}]: {v} holds the "
                             "bound), unbounded (±inf), none (no value)", "units": ""}
            out[v + "_unclipped"] = (dims, np.asarray(raw, float))
            out[v + "_unclipped"].attrs = {"long_name": f"{v} before clipping to the physical "
                                                        "range (meaningless where censored)",
                                           "units": "1"}
        with np.errstate(invalid="ignore"):
            ext = (ph[..., j] < num["phi_min_tested"]) | (ph[..., j] > num["phi_max_tested"])
        out[nm + "_extrapolated"] = (dims, ext)
        out[nm + "_extrapolated"].attrs = {"long_name": f"{nm} lies outside the tested φ̄ range",
                                           "units": ""}
    for k, (ln, u) in _VAR_ATTRS.items():
        if k in out:
            out[k].attrs.update({"long_name": ln, "units": u})
    out.attrs = dict(ds.attrs)
    out.attrs.update(state_attrs(ds))
    out.attrs.update({
        "analysis": "per-combination logistic regression of clogged on φ̄ (Di Vaira et al. 2023 "
                    "eq. 4.1), bootstrap CIs (Appendix resampling)",
        "analysis_method": method, "analysis_covariate": covariate, "n_boot": int(n_boot),
        "analysis_seed": int(seed), "probabilities": ",".join(f"{p:g}" for p in probabilities),
        "ci_level": float(level), "ci_method": ci,
        "flags_doc": __doc__.split("How each combination is labelled")[1].split("The covariate")[0]
        .strip(),
    })
    return out


def fits_to_frame(fits: xr.Dataset):
    """A flat pandas table of a :func:`fit_dataset` result (one row per combination), for CSV."""
    import pandas as pd

    if not fits.dims:
        return pd.DataFrame({k: [v.values.item()] for k, v in fits.variables.items()})
    df = fits.to_dataframe()
    return df.reset_index()
