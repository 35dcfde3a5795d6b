"""What state a campaign dataset is in, so that no analysis output can hide it.

* :func:`fingerprint` — a content hash of the trial outcomes (trial identities, status,
  ``clogged``, ``phi_achieved``) and the grid coordinates. It ignores when the dataset was
  written (``created``), so collecting the same records twice gives the same fingerprint, and it
  changes as soon as one more trial has finished.
* :func:`trial_counts` — finished (done), failed and pending trials.
* :func:`state_attrs` — both, as the ``dataset_*`` attributes a fits dataset carries.
* :func:`fits_current` — whether a fits dataset was fitted to this dataset with these settings
  (and why not).
* :func:`require_done` — refuse a dataset with no successfully finished trial.
* :func:`pending_text` — "132 of 162 trials pending", or None for a complete dataset.
"""
from __future__ import annotations

import hashlib

import numpy as np
import xarray as xr

__all__ = ["fingerprint", "trial_counts", "state_attrs", "fits_current", "require_done",
           "pending_text", "NoFinishedTrial", "OUTCOME_VARIABLES"]

#: The per-trial variables whose values define "the same data" for a fit.
OUTCOME_VARIABLES = ("trial_id", "status", "clogged", "phi_achieved")


class NoFinishedTrial(ValueError):
    """The dataset has no trial with status ``done``: there is nothing to fit or plot."""


def _canonical_bytes(da: xr.DataArray) -> bytes:
    da = da.transpose(*sorted(da.dims))
    vals = np.asarray(da.values)
    head = f"{da.name}|{','.join(da.dims)}|{vals.shape}|".encode()
    if vals.dtype.kind in "USO":
        return head + "\x00".join(str(v) for v in vals.ravel()).encode("utf-8")
    arr = vals.astype(np.float64)
    arr = np.where(np.isnan(arr), np.nan, arr)   # one NaN bit pattern, whatever the file wrote
    return head + arr.tobytes()


def fingerprint(ds: xr.Dataset) -> str:
    """sha256 (hex) of the trial outcomes and grid coordinates of a campaign dataset."""
    h = hashlib.sha256()
    for name in sorted(n for n in ds.coords if n != "sample"):
        h.update(_canonical_bytes(ds.coords[name].rename(name)))
    for name in OUTCOME_VARIABLES:
        if name in ds:
            h.update(_canonical_bytes(ds[name].rename(name)))
    return h.hexdigest()


def trial_counts(ds: xr.Dataset) -> dict[str, int]:
    """{"done", "failed", "pending", "total"} trial counts of a campaign dataset."""
    if "status" in ds:
        status = np.asarray(ds["status"].values).astype(str)
    else:
        status = np.full(ds["clogged"].shape, "done")
    out = {s: int((status == s).sum()) for s in ("done", "failed", "pending")}
    out["total"] = int((status != "unused").sum())   # unused: adaptive cells never planned
    return out


def pending_text(counts: dict) -> str | None:
    """"24 of 48 trials pending" (None when no trial is pending)."""
    if counts.get("pending", 0) <= 0:
        return None
    return f"{counts['pending']} of {counts['total']} trials pending"


def state_attrs(ds: xr.Dataset) -> dict:
    """The dataset's state as fits attributes: its fingerprint, trial counts and completeness."""
    c = trial_counts(ds)
    return {"dataset_hash": fingerprint(ds), "dataset_trials_total": c["total"],
            "dataset_trials_done": c["done"], "dataset_trials_failed": c["failed"],
            "dataset_trials_pending": c["pending"],
            "dataset_complete": "yes" if c["pending"] == 0 else "no",
            "dataset_pending_note": pending_text(c) or "none pending"}


def require_done(ds: xr.Dataset, where: str = "the dataset") -> dict:
    """The trial counts; raises :class:`NoFinishedTrial` when no trial is done."""
    c = trial_counts(ds)
    if c["done"] == 0:
        parts = [f"{c[k]} {k}" for k in ("failed", "pending") if c[k]]
        raise NoFinishedTrial(f"{where} has no successfully finished trial "
                              f"({', '.join(parts) or 'no trials'} of {c['total']}); "
                              "nothing to analyse yet")
    return c


def fits_current(fits: xr.Dataset, ds: xr.Dataset, *, n_boot: int | None = None) -> tuple[bool, str]:
    """(True, "") when ``fits`` was fitted to ``ds`` (same fingerprint) and, if ``n_boot`` is given,
    with that many resamples; else (False, the reason in words)."""
    old = fits.attrs.get("dataset_hash")
    if old is None:
        return False, "the fits do not record the dataset they came from"
    if str(old) != fingerprint(ds):
        was = fits.attrs.get("dataset_trials_done", "?")
        now = trial_counts(ds)["done"]
        return False, (f"the fits came from another version of the dataset ({was} finished "
                       f"trials then, {now} now)")
    if n_boot is not None and int(fits.attrs.get("n_boot", -1)) != int(n_boot):
        return False, (f"the fits used {fits.attrs.get('n_boot')} bootstrap resamples, "
                       f"{n_boot} were asked for")
    return True, ""
