"""Shared pieces of the ``clog`` CLI: the command group, the one-line user-error wrapper and the
store/dataset loaders.

Every error a user can cause prints one line naming the field and exits with status 2, before
anything is written.
"""
from __future__ import annotations

import functools
import sys
from pathlib import Path

import click

from ..errors import CampaignError


def user_errors(func):
    """Turn CampaignError / solver ParameterError into a one-line message and exit code 2."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except CampaignError as exc:
            click.echo(f"error: {exc.one_line()}", err=True)
            sys.exit(2)
        except Exception as exc:
            from solver.errors import ParameterError
            if isinstance(exc, ParameterError):
                click.echo(f"error: {' '.join(str(exc).split())}", err=True)
                sys.exit(2)
            raise

    return wrapper


@click.group()
@click.version_option(package_name="clogcampaign")
def main():
    """clog: clogging campaigns with the coupled LBM–DEM method of Di Vaira et al. (2023)."""


def load_campaign_file(file):
    from ..spec import load_campaign
    return load_campaign(file)


def store_for(spec, store):
    from ..store import Store, default_store
    return Store(Path(store) if store else default_store(spec.name))


from ..store import open_store  # noqa: E402,F401  (the CLI's commands open stores through it)


def open_dataset(dir_):
    """The store's dataset.nc, or a one-line error naming DIR."""
    import xarray as xr
    path = Path(dir_) / "dataset.nc"
    if not path.is_file():
        raise CampaignError("DIR", f"{path} not found; run `clog run` or `clog collect` first")
    return xr.load_dataset(path)
