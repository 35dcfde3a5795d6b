"""``clog`` solver commands: verify, trial, bench."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from ..errors import CampaignError
from .common import main, user_errors

#: solver.backend.BACKENDS, spelled out so that `clog --help` does not import the solver
BACKENDS = ("cpu", "cuda")


@main.command()
@click.option("--quick", is_flag=True, help="Only the quick cases.")
@click.option("--only", "group", type=click.Choice(["lbm", "dem", "coupled", "stability"]), default=None)
@click.option("--case", "names", multiple=True, metavar="NAME",
              help="Only the case of this name (repeat), e.g. f32_mass_drift; with --only or "
                   "--quick, the case must also be in that selection.")
@click.option("--json", "json_path", type=click.Path(dir_okay=False), default=None)
@click.option("--plots", "plots_dir", type=click.Path(file_okay=False), default=None,
              help="Also draw the verification plots (e.g. figure 5 trajectories) into DIR.")
@user_errors
def verify(quick, group, names, json_path, plots_dir):
    """Run the verification cases; print case, value, reference, tolerance, pass."""
    from solver.verification import case_names, run_cases
    unknown = [n for n in names if n not in case_names()]
    if unknown:
        raise CampaignError("--case", f"no verification case {unknown[0]!r}; allowed: "
                            + ", ".join(case_names()))
    records = run_cases(group, quick=quick, names=set(names))
    if not records:
        raise CampaignError("--only", f"no verification cases registered for {group or 'any group'}")
    w = max(len(r.name) for r in records)
    click.echo(f"{'case':<{w}}  {'group':<9} {'value':>12} {'reference':>12} {'tolerance':>10} units  pass")
    for r in records:
        click.echo(f"{r.name:<{w}}  {r.group:<9} {r.value:>12.5g} {r.reference:>12.5g} "
                   f"{r.tolerance:>10.3g} {r.units:<5}  "
                   f"{'report' if r.report_only else 'yes' if r.passed else 'NO'}"
                   + (f"  ({r.note})" if r.note else ""))
    if json_path:
        Path(json_path).write_text(json.dumps([r.as_dict() for r in records], indent=1, default=float))
    if plots_dir:
        from analysis import coupled_plots, verification_plots
        Path(plots_dir).mkdir(parents=True, exist_ok=True)
        paths = [p for plot in (verification_plots.plot_figure4, verification_plots.plot_figure5,
                                verification_plots.plot_psm_interior,
                                coupled_plots.plot_coupled)
                 for p in plot(records, Path(plots_dir))]
        for p in paths:
            click.echo(f"plot: {p}")
    n_fail = sum(not r.passed for r in records if not r.report_only)
    n_rep = sum(r.report_only for r in records)
    click.echo(f"{len(records) - n_rep - n_fail} passed, {n_fail} failed"
               + (f", {n_rep} reported" if n_rep else ""))
    sys.exit(1 if n_fail else 0)

@main.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--point", "assignments", multiple=True, metavar="AXIS=VALUE",
              help="Grid value of an axis (repeat); axes with one value need none.")
@click.option("--trial", "trial_index", type=click.IntRange(0), default=0, show_default=True,
              help="Trial index: same seed as that trial of the campaign.")
@click.option("--vtk", "vtk_dir", type=click.Path(file_okay=False), default=None,
              help="Write ParaView output (particles .vtu, fluid .vti, trial.pvd) here.")
@click.option("--every", type=click.IntRange(1), default=1000, show_default=True,
              help="LBM steps between snapshots (VTK and --particles).")
@click.option("--vtk-at-D", "vtk_at_d", default=None, metavar="D1,D2,...",
              help="With --vtk: write only the first snapshot at or after each of these D̄ "
                   "(e.g. where a finished trial's exit rate dipped).")
@click.option("--particles", type=click.Path(dir_okay=False), default=None,
              help="Write every snapshot's particles (and the cell) to this netCDF file, for "
                   "the deposit figures (analysis.snapshots, make reference-case-page).")
@click.option("--backend", type=click.Choice(BACKENDS), default=None,
              help="Run the LBM and the coupling here instead of on the campaign's scene.backend "
                   "(cuda: the cuda extra and an NVIDIA device; docs/gpu.md).")
@click.option("--json", "json_path", type=click.Path(dir_okay=False), default=None)
@user_errors
def trial(file, assignments, trial_index, vtk_dir, every, vtk_at_d, particles, backend, json_path):
    """Run one trial of a campaign point (optionally with VTK output) and print its outcome."""
    from ..single import parse_at_d, run_single
    rec, info = run_single(file, assignments, trial_index, vtk_dir, every, backend=backend,
                           particles=particles, vtk_at_d=parse_at_d(vtk_at_d))
    for k, v in info.items():
        click.echo(f"{k}: {v}")
    keys = ("status", "clogged", "failure_reason", "D_clog", "t_clog", "D_end", "t_end",
            "phi_achieved", "n_sub", "n_sub_reason", "wall_time")
    for k in keys:
        if k in rec:
            click.echo(f"{k}: {rec[k]}")
    if json_path:
        Path(json_path).write_text(json.dumps(rec, indent=1, default=float))

@main.group()
def bench():
    """Benchmarks: ratios against baselines measured in the same run."""

def _bench_out(rows, json_path):
    import pandas as pd
    with pd.option_context("display.width", 200, "display.max_columns", 30,
                           "display.float_format", "{:.4g}".format):
        click.echo(pd.DataFrame(rows).to_string(index=False))
    if json_path:
        Path(json_path).write_text(json.dumps(rows, indent=1, default=float))

benchmarks = {  # name: (module with run_benchmark(quick) -> list[dict], help)
    "lbm": ("solver.lbm.bench",
            "MLUPS of the LBM kernel vs the memory-bandwidth roofline (and lbmpy if installed)."),
    "dem": ("solver.dem.bench", "Contact-search cost vs particle count (cell lists vs brute force)."),
    "trial": ("solver.coupling.bench",
              "Coupled step cost breakdown (LBM, mapping, DEM, DLVO) vs the bare LBM, and the "
              "'model only what a scene needs' switch timings (with/without on the same state), "
              "same run."),
}

#: benchmarks with a CUDA backend version: name -> module (docs/gpu.md)
cuda_benchmarks = {"lbm": "solver.lbm.cuda_bench", "trial": "solver.coupling.cuda_bench"}


def _bench_command(name, module, help_text):
    cuda_module = cuda_benchmarks.get(name)

    @click.option("--quick", is_flag=True)
    @click.option("--json", "json_path", type=click.Path(dir_okay=False), default=None)
    @user_errors
    def command(quick, json_path, backend="cpu"):
        import importlib
        if backend == "cuda":
            from solver.backend import require
            require("cuda", "--backend")
        mod = cuda_module if backend == "cuda" else module
        _bench_out(importlib.import_module(mod).run_benchmark(quick=quick), json_path)

    if cuda_module is not None:
        command = click.option(
            "--backend", type=click.Choice(BACKENDS), default="cpu", show_default=True,
            help="cuda: the CUDA backend's version of this benchmark, with the device's copy "
                 "bandwidth measured in the same run (docs/gpu.md).")(command)
    bench.command(name, help=help_text)(command)

for name, (module, help_text) in benchmarks.items():
    _bench_command(name, module, help_text)

@bench.command("workers")
@click.argument("dir", type=click.Path(file_okay=False))
@click.option("--checkpoint", type=click.Path(dir_okay=False), default=None,
              help="The trial state to time: a checkpoint of one of DIR's trials, named "
                   "<trial id>.ckpt (default: DIR's first checkpoint).")
@click.option("--warm", type=click.IntRange(min=0), default=100, show_default=True,
              help="Steps run untimed in each process first.")
@click.option("--steps", type=click.IntRange(min=1), default=1000, show_default=True,
              help="Steps timed in each process.")
@click.option("--cores", type=click.IntRange(min=1), default=None,
              help="Cores to fill (default: this machine's).")
@click.option("--json", "json_path", type=click.Path(dir_okay=False), default=None)
@user_errors
def bench_workers(dir, checkpoint, warm, steps, cores, json_path):
    """Campaign throughput, 1 worker × all cores' threads against one 1-thread worker per core,
    on the same checkpointed state of one of DIR's trials (alternating rounds; the machine
    should be otherwise idle)."""
    from ..bench_workers import run_workers_bench
    _bench_out(run_workers_bench(dir, checkpoint, warm, steps, cores), json_path)


def _records_file(option: str, path: str, need: set, under: str | None = None):
    """The JSON of an earlier run's records (``option``'s file): a non-empty list of dicts with the
    keys ``need`` — or, with ``under``, a dict holding that list under that key — else a one-line
    CampaignError naming the option."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise CampaignError(option, f"{path}: not a readable JSON file ({exc})")
    recs = (data.get(under) if isinstance(data, dict) else None) if under else data
    if not (isinstance(recs, list) and recs and all(isinstance(r, dict) and need <= set(r) for r in recs)):
        where = f"a non-empty list '{under}'" if under else "a non-empty list"
        raise CampaignError(option, f"{path}: must hold {where} of records with keys "
                                    f"{', '.join(sorted(need))}")
    return data


@bench.command("accuracy")
@click.option("--quick", is_flag=True, help="Small subset: d/δx 6, 10; BGK τ 1, TRT τ 1.5; f64; LBM cases.")
@click.option("--json", "json_path", type=click.Path(dir_okay=False), default=None)
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False), default=None,
              help="Pareto plot (.png/.pdf/.svg); with --doc defaults to the page's name + .png.")
@click.option("--doc", "doc_path", type=click.Path(dir_okay=False), default=None,
              help="Write the generated page (docs/speed-vs-error.md).")
@click.option("--budget", "budget_path", type=click.Path(dir_okay=False), default=None,
              help="Write the tier error budgets (clogcampaign/data/fidelity_budget.json).")
@click.option("--errors-from", "errors_from", type=click.Path(dir_okay=False), default=None,
              help="Reuse the errors of an earlier --json; measure only the cost.")
@click.option("--reuse-cost", is_flag=True,
              help="With --errors-from: reuse its costs too (measure nothing of the grid).")
@click.option("--psm-variants", "psm_variants", is_flag=True,
              help="Also run the PSM weighting/solid-operator sweep (sphere-array drag, B2/B1 × "
                   "NEBB/SC3, d/δx 6, 8, 10, BGK τ 1, and one small-box trial each; ≈ 7 min of "
                   "one core) for the page.")
@click.option("--variants-json", "variants_json", type=click.Path(dir_okay=False), default=None,
              help="Write the PSM variant records (with --psm-variants).")
@click.option("--variants-from", "variants_from", type=click.Path(dir_okay=False), default=None,
              help="Reuse the PSM variant records of an earlier --variants-json.")
@click.option("--calibrated", "calibrated_run", is_flag=True,
              help="Also run the particle cases with the calibrated hydrodynamic radius at the "
                   "fast-tier candidates (d/δx 6 and 8 BGK τ 1, d/δx 6 TRT τ 0.8; ΔR from "
                   "clogcampaign/data/hydrodynamic_radius.json) for the page.")
@click.option("--calibrated-json", "calibrated_json", type=click.Path(dir_okay=False), default=None,
              help="Write the calibrated records (with --calibrated).")
@click.option("--calibrated-from", "calibrated_from", type=click.Path(dir_okay=False), default=None,
              help="Reuse the calibrated records of an earlier --calibrated-json.")
@user_errors
def accuracy(quick, json_path, plot_path, doc_path, budget_path, errors_from, reuse_cost,
             psm_variants, variants_json, variants_from, calibrated_run, calibrated_json,
             calibrated_from):
    """Error of the clogging-relevant verification cases vs cost (s/step, projected trial)."""
    import datetime
    import os
    import numba
    from ..provenance import commit_with_dirty, machine_description
    from analysis import accuracy_plots as ap
    from solver.verification import accuracy as acc
    if plot_path and Path(plot_path).suffix.lower() not in (".png", ".pdf", ".svg"):
        raise CampaignError("--plot", f"{plot_path}: suffix must be .png, .pdf or .svg")
    old = None
    if errors_from:
        old = _records_file("--errors-from", errors_from,
                            {"case", "resolution", "collision", "tau", "precision", "error"})
        configs = sorted({ap.config_key(r) for r in old})
        cases = ap.cases_of(old)
    else:
        configs, cases = None, None
    if reuse_cost and not errors_from:
        raise CampaignError("--reuse-cost", "needs --errors-from (the records whose costs it reuses)")
    if psm_variants and variants_from:
        raise CampaignError("--variants-from", "contradicts --psm-variants (reuse or run, not both)")
    if variants_json and not psm_variants:
        raise CampaignError("--variants-json", "needs --psm-variants (the records it writes)")
    variants = None
    if variants_from:
        variants = _records_file("--variants-from", variants_from,
                                 {"resolution", "weighting", "solid_operator", "c", "error"},
                                 under="drag")
    if calibrated_run and calibrated_from:
        raise CampaignError("--calibrated-from", "contradicts --calibrated (reuse or run, not both)")
    if calibrated_json and not calibrated_run:
        raise CampaignError("--calibrated-json", "needs --calibrated (the records it writes)")
    calibrated = None
    if calibrated_from:
        calibrated = _records_file("--calibrated-from", calibrated_from,
                                   {"case", "resolution", "collision", "tau", "precision", "error",
                                    "radius_offset_lu"})
    offsets = None
    if calibrated_run:
        from ..hydro_radius import radius_offset
        offsets = {cfg: radius_offset(cfg[0], cfg[1], cfg[2]) for cfg in acc.CALIBRATED_CANDIDATES}
    load0 = os.getloadavg()
    records = acc.run_accuracy(cases=cases, quick=quick, errors_from=old, configs=configs,
                               cost=not reuse_cost, progress=lambda s: click.echo(s, err=True))
    load = os.getloadavg()
    if psm_variants:
        from solver.verification import psm_variants as pv
        variants = {"drag": pv.run_variants(progress=lambda s: click.echo(s, err=True)),
                    "trial": pv.run_trials(progress=lambda s: click.echo(s, err=True))}
        if variants_json:
            Path(variants_json).write_text(json.dumps(variants, indent=1, default=float))
    if calibrated_run:
        calibrated = acc.run_calibrated(offsets, progress=lambda s: click.echo(s, err=True))
        if calibrated_json:
            Path(calibrated_json).write_text(json.dumps(calibrated, indent=1, default=float))
    click.echo(ap.text_table(records))
    if json_path:
        Path(json_path).write_text(json.dumps(records, indent=1, default=float))
    budgets = acc.tier_budgets(records)
    if budget_path:
        Path(budget_path).write_text(json.dumps(budgets, indent=1, default=float))
    if plot_path and not doc_path:
        ap.plot_pareto(records, budgets, plot_path)
    if doc_path:
        threads_err = sorted({r["details"].get("numba_threads") for r in records
                              if isinstance(r.get("details"), dict) and "numba_threads" in r["details"]})
        meta = {"command": "clog bench accuracy" + (" --quick" if quick else "")
                + (f" --errors-from {errors_from}" if errors_from else "")
                + (" --reuse-cost" if reuse_cost else "")
                + (" --psm-variants" if psm_variants else "")
                + (f" --variants-from {variants_from}" if variants_from else "")
                + (" --calibrated" if calibrated_run else "")
                + (f" --calibrated-from {calibrated_from}" if calibrated_from else ""),
                "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
                "commit": commit_with_dirty("solver"), "machine": machine_description() + (
                    f" (this run; the reused costs are from the run that wrote {errors_from}, whose "
                    "machine it does not record)" if reuse_cost else ""),
                "cpu_count": os.cpu_count(),
                "numba_threads_errors": ", ".join(map(str, threads_err)) or "not recorded",
                "numba_threads_cost": (", ".join(map(str, sorted({
                    r["cost_details"].get("threads") for r in records
                    if isinstance(r.get("cost_details"), dict)} - {None}))) or "not recorded")
                    if reuse_cost else numba.get_num_threads(),
                "loadavg_cost": (f"costs reused from {errors_from}" if reuse_cost else
                                 "{:.2f} {:.2f} {:.2f} before, {:.2f} {:.2f} {:.2f} after the cost run "
                                 "(1, 5, 15 min)".format(*load0, *load)),
                "errors_source": f"reused from {errors_from}" if errors_from else "this run",
                "cost_steps": "median of 20 single timed coupled steps after 5 warm-up steps; the smallest "
                              "of 2 round-robin passes over all configurations",
                "definitions": acc.DEFINITIONS}
        ap.write_page(records, budgets, doc_path, meta, png_path=plot_path, variants=variants,
                      calibrated=calibrated)
        click.echo(f"page: {doc_path}")
