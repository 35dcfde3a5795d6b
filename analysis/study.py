"""The reference-case study file (``campaigns/reference-case/study.yaml``): its schema and loading,
and the stores it names (:func:`open_store`). The page it drives is :mod:`analysis.reference_case`;
the reproduction page reads its ablations through :func:`load_study`."""
from __future__ import annotations

from pathlib import Path

import xarray as xr
import yaml
from pydantic import BaseModel, ConfigDict, ValidationError

from .reference_pairs import _subset
from .snapshots import SnapshotSpec


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Section(_Strict):
    title: str
    store: str
    note: str = ""
    #: grid values the section shows (e.g. {phi: 0.07} of a campaign that sweeps φ̄); all if empty
    select: dict[str, float] = {}


def section_ds(sec: Section, ds_of) -> xr.Dataset | None:
    """The section's dataset, cut to its ``select`` values."""
    ds = ds_of(sec.store)
    return ds if ds is None or not sec.select else _subset(ds, sec.select)


class Side(_Strict):
    store: str
    select: dict[str, float] = {}


class ComparisonSpec(_Strict):
    label: str
    a: Side          # the baseline
    b: Side          # the variant
    pool: str = ""   # comparisons of one variant at several φ̄: their pairs are also pooled


class Study(_Strict):
    title: str
    intro: str = ""
    sections: list[Section]
    comparisons: list[ComparisonSpec] = []
    snapshots: list[SnapshotSpec] = []


def load_study(path) -> Study:
    """The validated study file (ValueError with one line naming the field)."""
    try:
        data = yaml.safe_load(Path(path).read_text())
        return Study.model_validate(data)
    except OSError as exc:
        raise ValueError(f"{path}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: not YAML ({str(exc).splitlines()[0]})") from None
    except ValidationError as exc:
        e = exc.errors()[0]
        raise ValueError(f"{path}: {'.'.join(str(p) for p in e['loc']) or 'file'}: {e['msg']}") from None


def open_store(root: Path, store: str) -> xr.Dataset | None:
    """The store's collected dataset, or None when it has none yet."""
    f = root / store / "dataset.nc"
    if not f.is_file():
        return None
    with xr.open_dataset(f) as ds:
        return ds.load()
