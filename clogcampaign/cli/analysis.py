"""``clog`` analysis commands: analyze, report."""
from __future__ import annotations

from pathlib import Path

import click

from ..errors import CampaignError
from .common import main, open_dataset, user_errors


def finished_dataset(dir_):
    """The store's dataset, refused in one line when no trial of it has finished; warns when the
    store holds trial records that dataset.nc does not include yet."""
    from analysis.state import NoFinishedTrial, require_done
    ds = open_dataset(dir_)
    try:
        counts = require_done(ds, f"{Path(dir_) / 'dataset.nc'}")
    except NoFinishedTrial as exc:
        raise CampaignError("DIR", f"{exc}; run `clog run` first") from None
    newer = records_not_collected(dir_, ds, counts)
    note = (f"{Path(dir_) / 'dataset.nc'} is older than the store: {newer} finished trial "
            f"record(s) are not in it; run `clog collect {dir_}` to include them") if newer else ""
    if note:
        click.echo(f"warning: {note}", err=True)
    return ds, note


def records_not_collected(dir_, ds, counts) -> int:
    """How many more finished-trial records the store's trials/ holds than dataset.nc counts."""
    trials = Path(dir_) / "trials"
    if not trials.is_dir() or "trial_id" not in ds:
        return 0
    ids = set(ds["trial_id"].values.astype(str).ravel())
    present = sum(1 for p in trials.glob("*.json") if p.stem in ids)
    return max(0, present - counts["done"] - counts["failed"])


@main.command()
@click.argument("dir", type=click.Path(file_okay=False))
@click.option("--n-boot", type=click.IntRange(0, 100_000), default=1000, show_default=True,
              help="Bootstrap resamples per combination for the 95 % CIs (0: no CIs).")
@click.option("--seed", type=click.IntRange(0), default=0, show_default=True,
              help="Seed of the bootstrap resampling (same seed, same CIs).")
@user_errors
def analyze(dir, n_boot, seed):
    """Fit the log-odds model ln(P/(1−P)) = β0 + β1 φ̄ per combination of the other axes, with
    bootstrap CIs of φ̄5 and φ̄95: writes DIR/fits.nc and DIR/fits.csv."""
    from analysis.fit import fit_dataset, fits_to_frame
    from analysis.state import pending_text, trial_counts
    from ..collect import write_dataset
    ds, _ = finished_dataset(dir)
    fits = fit_dataset(ds, n_boot=n_boot, seed=seed)
    write_dataset(fits, Path(dir) / "fits.nc")
    fits_to_frame(fits).to_csv(Path(dir) / "fits.csv", index=False)
    pending = pending_text(trial_counts(ds))
    click.echo(f"{Path(dir) / 'fits.nc'} and fits.csv written"
               + (f" ({pending}: the fits are of a partial campaign)" if pending else ""))


@main.command()
@click.argument("dir", type=click.Path(file_okay=False))
@click.option("--n-boot", type=click.IntRange(0, 100_000), default=None,
              help="Bootstrap resamples for the CIs. Default: reuse DIR/fits.nc when it was "
                   "fitted to the current dataset, else refit with 1000.")
@user_errors
def report(dir, n_boot):
    """Write DIR/report/index.html (self-contained) and its PNG/PDF figures.

    Uses DIR/fits.nc only when it was fitted to the current DIR/dataset.nc (and with --n-boot
    resamples, when given); otherwise the fits are recomputed, and the command says so.
    """
    import xarray as xr
    from analysis.fit import fit_dataset
    from analysis.report import write_report
    from analysis.state import fits_current
    ds, data_note = finished_dataset(dir)
    fits_path = Path(dir) / "fits.nc"
    fits, note = None, ""
    if fits_path.is_file():
        old = xr.load_dataset(fits_path)
        ok, why = fits_current(old, ds, n_boot=n_boot)
        if ok:
            fits = old
        else:
            note = f"{fits_path} not used: {why}; refitted by clog report"
            seed = int(old.attrs.get("analysis_seed", 0))
    if fits is None:
        fits = fit_dataset(ds, n_boot=1000 if n_boot is None else n_boot,
                           seed=seed if note else 0)
    if note:
        click.echo(f"note: {note}", err=True)
    html = write_report(ds, fits, Path(dir) / "report",
                        fits_note=" ".join(f"{n}." for n in (data_note, note) if n))
    click.echo(f"report: {html}")
