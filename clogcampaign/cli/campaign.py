"""``clog`` campaign commands: plan, run, status, collect."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from ..errors import CampaignError
from .common import load_campaign_file, main, open_store, store_for, user_errors

#: Derived columns ``clog plan`` prints (all of them go to --json).
PLAN_COLUMNS = ("w_d_effective", "a_d_effective", "v_mean_si", "St", "G_si", "Ad_w", "Ad_p", "A132", "A131", "tau", "dt_si", "v_mean_lu",
                "mach_lu", "n_sub", "lbm_steps_estimate", "est_trial_s", "P_true")


@main.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--power", is_flag=True, help="Expected CI width of φ̄5/φ̄95 vs trials per φ̄ "
              "(synthetic-logistic model), before any simulation.")
@click.option("--phi50", type=float, default=None, help="Guessed φ̄50 for --power (default: the "
              "campaign's synthetic: block).")
@click.option("--width", type=float, default=None, help="Guessed logistic width s for --power "
              "(default: the campaign's synthetic: block).")
@click.option("--n-rep", type=click.IntRange(10, 10_000), default=200, show_default=True,
              help="Simulated campaigns per row of --power (fewer: faster, noisier).")
@click.option("--json", "json_path", type=click.Path(dir_okay=False), default=None,
              help="Also write the full table to this JSON file (the derived parameters per grid "
                   "point; with --power, every column of the CI-width table).")
@user_errors
def plan(file, power, phi50, width, n_rep, json_path):
    """Show grid points, trials and derived parameters of a campaign (writes nothing but --json)."""
    from ..plan import column_header, n_sub_lines, plan_table, power_json, power_summary, power_table
    spec, text = load_campaign_file(file)
    if power:
        results = power_table(spec, phi50, width, n_rep=n_rep)
        click.echo(power_summary(spec, results))
        if json_path:
            Path(json_path).write_text(json.dumps(power_json(spec, results), indent=1))
            click.echo(f"full table: {json_path}")
        return
    info, rows = plan_table(spec)
    for k, v in info.items():
        click.echo(f"{k}: {v}")
    import pandas as pd
    df = pd.DataFrame(rows)
    shown = [c for c in df.columns if c in spec.grid or c == "phi" or c in PLAN_COLUMNS]
    with pd.option_context("display.max_rows", 500, "display.width", 250,
                           "display.float_format", "{:.4g}".format):
        click.echo(df[shown].rename(columns=column_header).to_string(index=False))
    if "n_sub_reason" in df:
        click.echo("n_sub chosen by:")
        for line in n_sub_lines(spec, rows):
            click.echo(f"  {line}")
    if json_path:
        Path(json_path).write_text(json.dumps({"info": info, "points": rows}, indent=1, default=float))


@main.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--store", type=click.Path(file_okay=False), default=None,
              help="Store directory (default runs/<name>).")
@click.option("--workers", type=click.IntRange(1, 1024), default=1, show_default=True)
@click.option("--executor", type=click.Choice(["local", "dask"]), default="local", show_default=True)
@click.option("--scheduler", default=None, help="Dask scheduler address (with --executor dask).")
@click.option("--slurm", default=None, help="JSON of the SLURM worker jobs (with --executor dask): "
              "jobs, queue, account, cores, processes, memory, walltime, job_extra_directives, "
              "job_script_prologue, interface, scheduler_host, local_directory, log_directory, "
              "python; e.g. '{\"jobs\": 4, \"cores\": 8, \"memory\": \"16GB\", "
              "\"walltime\": \"04:00:00\"}'.")
@click.option("--force-new", is_flag=True, help="Discard a store holding a different campaign.")
@click.option("--retry-failed", is_flag=True, help="Rerun trials recorded as failed.")
@click.option("--max-trials", type=click.IntRange(min=1), default=None,
              help="Run at most this many pending trials, then stop (the rest stay pending).")
@click.option("--point", "assignments", multiple=True, metavar="AXIS=VALUE",
              help="Run only the trials of the grid points with this value of an axis (repeat "
                   "for several axes); the rest stay pending, in the same store.")
@click.option("--no-progress", is_flag=True, help="No progress bar.")
@user_errors
def run(file, store, workers, executor, scheduler, slurm, force_new, retry_failed, max_trials,
        assignments, no_progress):
    """Run (or resume) every pending trial of a campaign, then collect the dataset."""
    from ..collect import collect
    from ..runner import run_campaign
    spec, text = load_campaign_file(file)
    if executor != "dask" and (scheduler or slurm):
        raise CampaignError("--executor", "--scheduler/--slurm need --executor dask")
    from ..spec import is_adaptive
    if retry_failed and is_adaptive(spec):
        raise CampaignError("--retry-failed", "not available with sampling: adaptive (later rounds "
                            "were chosen from the outcomes without the failed trials)")
    if scheduler and slurm:
        raise CampaignError("--slurm", "give either --scheduler or --slurm, not both")
    only = None
    if assignments:
        if is_adaptive(spec):
            raise CampaignError("--point", "not available with sampling: adaptive (its rounds "
                                "are chosen from the outcomes of every point)")
        from ..single import parse_assignments
        only = parse_assignments(spec, assignments)
    slurm_opts = None
    if slurm:
        from ..slurm import parse_slurm_json
        slurm_opts = parse_slurm_json(slurm).model_dump(exclude_unset=True)
    if executor == "dask":
        try:
            import dask.distributed  # noqa: F401
        except ImportError:
            raise CampaignError("--executor", "dask is not installed; pip install '.[dask]'") from None
        if slurm_opts is not None:
            try:
                import dask_jobqueue  # noqa: F401
            except ImportError:
                raise CampaignError("--slurm", "dask-jobqueue is not installed; pip install '.[dask]'") from None
    from ..plan import derive_all
    derive_all(spec)  # impossible parameters are refused before anything is written
    if spec.model == "lbm-dem" and executor == "local":   # dask workers check on their hosts
        from solver.backend import require
        require(spec.scene.backend, "scene.backend")
    st = store_for(spec, store)
    mode = st.check_campaign(text, force_new=force_new)
    st.create(text, mode)
    summary = run_campaign(spec, text, st, workers=workers, executor=executor, scheduler=scheduler,
                           slurm=slurm_opts, retry_failed=retry_failed, progress=not no_progress,
                           max_trials=max_trials, only=only)
    for p in summary.corrupt:
        click.echo(f"warning: corrupt trial record moved aside and rerun: {p}", err=True)
    if summary.interrupted:
        click.echo(f"interrupted: {summary.done + summary.failed}/{summary.total} trials finished; "
                   "run the same command again to resume", err=True)
        sys.exit(130)
    if summary.done + summary.failed == 0:   # every trial claimed by other runners, none finished
        click.echo(f"{spec.name}: no trial has finished yet ({summary.skipped_claimed} claimed by "
                   "another runner); no dataset written — `clog collect` once they finish")
        return
    collect(spec, text, st)
    click.echo(f"{spec.name}: ran {summary.ran}; {summary.done} done, {summary.failed} failed of {summary.total}"
               + (f" ({summary.skipped_claimed} claimed by another runner)" if summary.skipped_claimed else "")
               + f"; dataset {st.root / 'dataset.nc'}")


@main.command()
@click.argument("dir", type=click.Path(file_okay=False))
@click.option("--progress", is_flag=True,
              help="Also where each running or interrupted trial has got to, read from its "
                   "checkpoint (a paper-tier checkpoint is ~100 MB: ~0.5 s each).")
@user_errors
def status(dir, progress):
    """Done / failed / running / pending trials per axis value of a store."""
    from ..status import checkpointed_trials, progress_lines, status_table
    spec, text, st = open_store(dir)
    click.echo(status_table(spec, st))
    if progress:
        for line in progress_lines(spec, st):
            click.echo(line)
    elif checkpointed_trials(st):
        click.echo(f"{len(checkpointed_trials(st))} trial(s) with a checkpoint: "
                   f"`clog status {dir} --progress` says where each has got to")


@main.command()
@click.argument("dir", type=click.Path(file_okay=False))
@user_errors
def collect(dir):
    """Write DIR/dataset.nc from the finished trial records."""
    from ..collect import collect as _collect
    spec, text, st = open_store(dir)
    ds = _collect(spec, text, st)
    if ds.attrs.get("corrupt_records"):
        click.echo(f"warning: {ds.attrs['corrupt_records_note']}; `clog run` reruns them", err=True)
    n = {s: int((ds["status"] == s).sum()) for s in ("done", "failed", "pending")}
    click.echo(f"{st.root / 'dataset.nc'}: {n['done']} done, {n['failed']} failed, {n['pending']} pending")
