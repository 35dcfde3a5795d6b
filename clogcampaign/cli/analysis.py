"""``clog`` analysis commands: analyze, report."""
from __future__ import annotations

from pathlib import Path

import click

from .common import main, open_dataset, user_errors



@main.command()
@click.argument("dir", type=click.Path(file_okay=False))
@click.option("--n-boot", type=click.IntRange(0, 100_000), default=1000, show_default=True)
@click.option("--seed", type=click.IntRange(0), default=0, show_default=True)
@user_errors
def analyze(dir, n_boot, seed):
    """Fit the log-odds model (4.1) per combination: DIR/fits.nc and DIR/fits.csv."""
    from analysis.fit import fit_dataset, fits_to_frame
    from ..collect import write_dataset
    ds = open_dataset(dir)
    fits = fit_dataset(ds, n_boot=n_boot, seed=seed)
    write_dataset(fits, Path(dir) / "fits.nc")
    fits_to_frame(fits).to_csv(Path(dir) / "fits.csv")
    click.echo(f"{Path(dir) / 'fits.nc'} and fits.csv written")

@main.command()
@click.argument("dir", type=click.Path(file_okay=False))
@click.option("--n-boot", type=click.IntRange(0, 100_000), default=1000, show_default=True)
@user_errors
def report(dir, n_boot):
    """Write DIR/report/index.html (self-contained) and its PNG/PDF figures."""
    import xarray as xr
    from analysis.report import write_report
    ds = open_dataset(dir)
    fits_path = Path(dir) / "fits.nc"
    if fits_path.is_file():
        fits = xr.load_dataset(fits_path)
    else:
        from analysis.fit import fit_dataset
        fits = fit_dataset(ds, n_boot=n_boot)
    html = write_report(ds, fits, Path(dir) / "report")
    click.echo(f"report: {html}")
