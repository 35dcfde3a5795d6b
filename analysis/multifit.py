"""Multi-parameter log-odds fit of (4.1): ln(P/(1−P)) = β0 + Σ_i β_i X_i over several axes at once.

The paper reduces (4.1) to X1 = φ̄ per combination; this fits the full form over chosen axes
(default: φ̄ and every non-φ̄ axis with more than one value, zipped axes included as their own
coordinates) to all finished trials of the campaign, grouped per grid point as binomial counts.

* Estimation: statsmodels binomial GLM (MLE), with Wald standard errors, z, p and 95 % CIs in a
  coefficient table (:attr:`MultiFit.table`).
* Separation: checked before fitting with the linear program of Konis (2007) — is there a
  direction β ≠ 0 with x·β ≥ 0 at every clog and ≤ 0 at every non-clog? If so the MLE does not
  exist; the fit then uses Firth's penalised likelihood (:func:`analysis.logistic.fit_logistic`)
  and the table is labelled ``method = "firth"`` (its standard errors are from the penalised
  information, Wald-type, and approximate).
* Identifiability: before fitting, every covariate is checked on the grid points that have a
  finished trial (:func:`identifiable_terms`). A covariate that is constant there (e.g. only one
  w/d has finished) or a linear function of the intercept and the covariates kept before it (e.g.
  two axes zipped together, or a partial store where two axes vary together) has no coefficient
  the data can determine: it is dropped from the model and listed in :attr:`MultiFit.dropped`
  with the reason; the coefficient table shows it with no value and that reason.
* :meth:`MultiFit.phi_at` gives φ̄_P at any values of the other axes:
  φ̄_P = (logit P − β0 − Σ_{i≠φ̄} β_i X_i)/β_φ̄.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import xarray as xr
from scipy import optimize, stats

from .fit import other_dims
from .logistic import fit_logistic

__all__ = ["fit_multi", "MultiFit", "separated_lp", "identifiable_terms"]


def identifiable_terms(X, names) -> tuple[list[int], dict[str, str]]:
    """Columns of the design ``X`` (column 0 the intercept) the data can identify.

    Returns (indices kept, {dropped name: reason}). A column is dropped when it is constant over
    the rows or adds nothing to the rank of the intercept and the columns kept before it.
    """
    X = np.asarray(X, float)
    keep, dropped = [0], {}
    for j in range(1, X.shape[1]):
        col = X[:, j]
        if col.size == 0 or np.ptp(col) == 0:
            val = f" ({names[j]} = {col[0]:g} only)" if col.size else ""
            dropped[names[j]] = f"constant in the finished trials{val}"
            continue
        Z = X[:, keep + [j]].copy()
        Z[:, 1:] = (Z[:, 1:] - Z[:, 1:].mean(0)) / Z[:, 1:].std(0)
        if np.linalg.matrix_rank(Z, tol=1e-8 * np.sqrt(len(Z))) < len(keep) + 1:
            others = ", ".join(names[k] for k in keep)
            dropped[names[j]] = (f"a linear function of {others} in the finished trials "
                                 "(the axes vary together there)")
            continue
        keep.append(j)
    return keep, dropped


def separated_lp(X, s, m) -> bool:
    """True if the grouped binomial data (design X with intercept, s of m) are (quasi-)separated."""
    X = np.asarray(X, float)
    s = np.asarray(s, float)
    m = np.asarray(m, float)
    Z = X.copy()
    mu, sd = Z[:, 1:].mean(0), Z[:, 1:].std(0)
    Z[:, 1:] = (Z[:, 1:] - mu) / np.where(sd > 0, sd, 1.0)
    rows, signs = [], []
    for i in range(len(s)):
        if s[i] > 0:
            rows.append(Z[i])
            signs.append(1.0)
        if m[i] - s[i] > 0:
            rows.append(Z[i])
            signs.append(-1.0)
    A = np.asarray(rows) * np.asarray(signs)[:, None]      # want A β ≥ 0
    k = Z.shape[1]
    res = optimize.linprog(-A.sum(0), A_ub=-A, b_ub=np.zeros(len(A)), bounds=[(-1, 1)] * k,
                           method="highs")
    return bool(res.status == 0 and -res.fun > 1e-7)


@dataclass
class MultiFit:
    names: list[str]
    beta: np.ndarray
    se: np.ndarray
    method: str
    separated: bool
    n_trials: int
    n_rows: int
    attrs: dict = field(default_factory=dict)
    #: covariates left out of the model because the data cannot identify them: {name: reason}
    dropped: dict = field(default_factory=dict)

    @property
    def table(self) -> pd.DataFrame:
        """One row per term: coef, se, z, p, 95 % Wald CI, method, and ``identified`` / ``note``
        (dropped terms are listed with no numbers and the reason)."""
        z = self.beta / self.se
        q = stats.norm.ppf(0.975)
        df = pd.DataFrame({"term": self.names, "coef": self.beta, "se": self.se, "z": z,
                           "p": 2 * stats.norm.sf(np.abs(z)), "ci_lo": self.beta - q * self.se,
                           "ci_hi": self.beta + q * self.se})
        df["method"] = self.method
        df["identified"] = True
        df["note"] = ""
        if self.dropped:
            gone = pd.DataFrame({"term": list(self.dropped), "method": "dropped",
                                 "identified": False,
                                 "note": [f"dropped: {r}" for r in self.dropped.values()]})
            df = pd.concat([df, gone], ignore_index=True)
        df.attrs = dict(self.attrs)
        return df

    def describe_dropped(self) -> str:
        """"w_d (constant in the finished trials (w_d = 1.2 only))", or "" when none is dropped."""
        return "; ".join(f"{n} ({r})" for n, r in self.dropped.items())

    def logit(self, **values) -> np.ndarray:
        eta = self.beta[0]
        for n, b in zip(self.names[1:], self.beta[1:]):
            eta = eta + b * np.asarray(values[n], float)
        return eta

    def probability(self, **values) -> np.ndarray:
        return 1.0 / (1.0 + np.exp(-self.logit(**values)))

    def phi_at(self, P: float, **others) -> np.ndarray:
        """φ̄ at which the model gives probability P, at the given values of the other axes."""
        if "phi" not in self.names:
            raise ValueError(f"φ̄ has no coefficient: dropped, {self.dropped.get('phi', 'not fitted')}")
        j = self.names.index("phi")
        rest = self.beta[0] + sum(b * np.asarray(others[n], float)
                                  for n, b in zip(self.names[1:], self.beta[1:]) if n != "phi")
        return (np.log(P / (1 - P)) - rest) / self.beta[j]


def _design(ds: xr.Dataset, axes):
    dims = other_dims(ds)
    done = ds["status"] == "done"
    s = (ds["clogged"] & done).sum("trial")
    m = done.sum("trial")
    cols = {}
    for a in axes:
        if a not in ds.coords:
            raise ValueError(f"axis {a!r} is not a coordinate of the dataset")
        cols[a] = xr.broadcast(ds[a], s)[0]
    order = dims + ["phi"]
    s_ = s.transpose(*order).values.ravel().astype(float)
    m_ = m.transpose(*order).values.ravel().astype(float)
    X = np.column_stack([np.ones_like(s_)] + [cols[a].transpose(*order).values.ravel().astype(float)
                                             for a in axes])
    keep = m_ > 0
    return X[keep], s_[keep], m_[keep]


def fit_multi(ds: xr.Dataset, axes: list[str] | None = None, method: str = "auto") -> MultiFit:
    """Fit (4.1) over ``axes`` (default: ``phi`` + every varying non-φ̄ axis); see module doc."""
    if axes is None:
        axes = ["phi"]
        for name, c in ds.coords.items():
            if name in ("phi", "trial", "sample") or c.ndim != 1:
                continue
            if c.dims[0] in other_dims(ds) and np.unique(c.values).size > 1 and \
                    np.issubdtype(c.dtype, np.number):
                axes.append(name)
    X, s, m = _design(ds, axes)
    if len(m) == 0:
        raise ValueError("no finished trial: nothing to fit")
    keep, dropped = identifiable_terms(X, ["const"] + list(axes))
    X = X[:, keep]
    names = [(["const"] + list(axes))[k] for k in keep]
    sep = separated_lp(X, s, m)
    if method == "mle" or (method == "auto" and not sep):
        import statsmodels.api as sm

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = sm.GLM(np.column_stack([s, m - s]), X, family=sm.families.Binomial()).fit()
        beta, se, used = np.asarray(r.params), np.asarray(r.bse), "mle"
        if sep:
            used = "mle-nonexistent"
    else:
        b, conv, _ = fit_logistic(X, s[None], m[None], method="firth")
        beta = b[0]
        eta = X @ beta
        p = 1 / (1 + np.exp(-eta))
        info = X.T @ (X * (m * p * (1 - p))[:, None])
        se = np.sqrt(np.diag(np.linalg.inv(info)))
        used = "firth"
    attrs = {k: ds.attrs.get(k) for k in ("synthetic", "fidelity", "campaign_name", "model")}
    return MultiFit(names=names, beta=beta, se=se, method=used, separated=sep,
                    n_trials=int(m.sum()), n_rows=int(len(m)), attrs=attrs, dropped=dropped)
