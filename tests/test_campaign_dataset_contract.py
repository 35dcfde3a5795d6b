"""The collected dataset keeps docs/dataset.md's promises: units and long_name on every variable,
typed attributes, and no lattice numerics on a synthetic campaign."""
from __future__ import annotations

import xarray as xr

from campaign_helpers import write_campaign
from clogcampaign.collect import collect
from clogcampaign.runner import run_campaign
from clogcampaign.spec import load_campaign
from clogcampaign.store import Store


def test_every_variable_has_units_and_long_name_and_attributes_are_typed(tmp_path):
    camp = write_campaign(tmp_path, name="syn", trials=2)
    spec, text = load_campaign(camp)
    st = Store(tmp_path / "store")
    st.create(text, st.check_campaign(text))
    run_campaign(spec, text, st, workers=1, progress=False, max_trials=4)
    collect(spec, text, st)
    ds = xr.open_dataset(st.root / "dataset.nc")
    missing = [n for n in ds.variables if n != "sample"
               and not {"units", "long_name"} <= set(ds[n].attrs)]
    assert missing == []
    assert isinstance(ds.attrs["trials"], (int,)) or ds.attrs["trials"].dtype.kind == "i"
    assert float(ds.attrs["stop_D"]) == ds.attrs["stop_D"] and not isinstance(ds.attrs["stop_D"], str)
    # a statistical model has no lattice: no numerics attributes pretend otherwise
    assert not [k for k in ds.attrs if k.startswith("numerics_")]
    assert ds.attrs["fidelity"] == "synthetic"
