"""analysis: statistics and figures of clogging campaigns (reads docs/dataset.md datasets only).

Modules (imported on demand; importing the package pulls in nothing heavy):

* :mod:`analysis.logistic` — batched binomial logistic fits (MLE, Firth) and exact 1-D separation.
* :mod:`analysis.bootstrap` — the Appendix bootstrap of φ̄_P (percentile or BCa), vectorised.
* :mod:`analysis.fit` — ``fit_dataset(ds, probabilities, n_boot, seed)``: φ̄5/φ̄95 per combination.
* :mod:`analysis.multifit` — ``fit_multi(ds, axes)``: (4.1) over several axes, coefficient table;
  covariates the finished trials cannot identify are dropped and listed.
* :mod:`analysis.state` — what state a dataset is in: content fingerprint, trial counts, whether
  fits were made from it, "N of M trials pending".
* :mod:`analysis.phi_range` — where a φ̄ value lies: tested, extrapolated, censored (beyond the
  physical 0–0.36), unbounded.
* :mod:`analysis.survival` — ``fit_survival(ds)``: exponential time-to-clog model, P at any run length.
* :mod:`analysis.power` — ``power_table(...)``: CI width against trials per φ̄ (``clog plan --power``).
* :mod:`analysis.plots`, :mod:`analysis.report` — figures and ``write_report(ds, fits, out_dir)``.
* :mod:`analysis.verdicts` — verdicts of the paper's claims (``clogcampaign.claims``) from datasets,
  deciding with a reduced scene only in the direction its reduction cannot fake.
* :mod:`analysis.reproduction` — the reproduction page (``docs/reproduction.md``) and its figures.
* :mod:`analysis.verification_plots` — solver verification figures (DEM engineer's).
"""
