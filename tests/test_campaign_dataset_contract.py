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


def test_every_fits_variable_and_attribute_is_documented(tmp_path):
    """docs/dataset.md names every variable and attribute of fits.nc (and so every fits.csv
    column): a new fits field without its documentation fails here."""
    import re
    from pathlib import Path
    from analysis.fit import fit_dataset
    camp = write_campaign(tmp_path, name="syn", trials=3)
    spec, text = load_campaign(camp)
    st = Store(tmp_path / "store")
    st.create(text, st.check_campaign(text))
    run_campaign(spec, text, st, workers=1, progress=False)
    ds = collect(spec, text, st)
    fits = fit_dataset(ds, n_boot=5, seed=0)
    doc = (Path(__file__).resolve().parents[1] / "docs" / "dataset.md").read_text()
    named = set(re.findall(r"`([A-Za-z0-9_]+)`", doc))
    # phi5_lo_flag etc. are documented by their pattern `<name>_flag` for each estimate and CI end
    patterned = {f"{e}{end}{suffix}" for e in ("phi5", "phi95") for end in ("", "_lo", "_hi")
                 for suffix in ("", "_flag", "_unclipped")}
    undocumented = [n for n in list(fits.data_vars) + list(fits.attrs)
                    if n not in named and n not in patterned and n not in ds.attrs]
    assert undocumented == []
