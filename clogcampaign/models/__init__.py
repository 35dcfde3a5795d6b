"""Trial models, looked up by the campaign's ``model`` key.

A model is a module with ``derive(spec, params)`` (the derived parameters of a grid point) and
``run(spec, params, seed, checkpoint=None)`` (one trial's outcome record: for ``lbm-dem``
:meth:`solver.trial.run.TrialResult.as_record`, the fields of docs/dataset.md). ``lbm-dem`` is the physics (``solver.run_trial``);
``synthetic-logistic`` is a clearly labelled statistical stand-in for planning and testing.
"""
from __future__ import annotations

from ..errors import CampaignError


def get_model(name: str):
    if name == "synthetic-logistic":
        from . import synthetic
        return synthetic
    if name == "lbm-dem":
        from . import lbm_dem
        return lbm_dem
    raise CampaignError("model", f"unknown model {name!r}; allowed: lbm-dem, synthetic-logistic")
