"""``clog calibrate``: the table of calibrated hydrodynamic radius offsets ΔR
(``clogcampaign/data/hydrodynamic_radius.json``), one dilute sphere-array drag calibration per
configuration of the accuracy grid (:mod:`solver.verification.hydrodynamic_radius`)."""
from __future__ import annotations

import datetime
import json
import os
import time
from pathlib import Path

import click

from ..errors import CampaignError
from .common import main, user_errors


def _write_json(path: Path, data) -> None:
    from ..store import atomic_write
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(path, (json.dumps(data, indent=1, sort_keys=True, default=float) + "\n").encode("utf-8"))


@main.command()
@click.option("--table", "table_path", type=click.Path(dir_okay=False), default=None,
              help="Table to write (default clogcampaign/data/hydrodynamic_radius.json).")
@click.option("--only", "only", multiple=True, metavar="KEY",
              help="Calibrate only these configurations (e.g. d10_bgk_tau1; repeat) and merge them "
                   "into the table; default every configuration of the accuracy grid.")
@click.option("--missing", is_flag=True, help="Calibrate only the configurations the table lacks.")
@click.option("--no-run", is_flag=True, help="Calibrate nothing (write --crosscheck / --doc only).")
@click.option("--crosscheck", "crosscheck_path", type=click.Path(dir_okay=False), default=None,
              help="Run the lbmpy cross-check (needs the bench extra) and write its records here "
                   "(JSON); with --doc and --no-run, an existing file is read instead.")
@click.option("--records-from", "records_path", type=click.Path(dir_okay=False), default=None,
              help="A `clog verify --json` file whose Zick & Homsy / figure 3 / calibrated records "
                   "go on the page.")
@click.option("--doc", "doc_path", type=click.Path(dir_okay=False), default=None,
              help="Write the generated page (docs/hydrodynamic-radius.md).")
@user_errors
def calibrate(table_path, only, missing, no_run, crosscheck_path, records_path, doc_path):
    """Calibrate ΔR (δx) per configuration: the PSM sphere mapped with R + ΔR has the hydrodynamic
    radius R in a dilute simple cubic array (Zick & Homsy c = 0.027). Each configuration is
    written as soon as it is done, so an interrupted run resumes with --missing."""
    import sys
    import numba
    from ..hydro_radius import TABLE_PATH, load_table
    from ..provenance import commit_with_dirty, machine_description
    from solver.verification import hydrodynamic_radius as hr
    path = Path(table_path) if table_path else TABLE_PATH
    grid = {hr.config_key(*cfg): cfg for cfg in hr.calibration_grid()}
    for key in only:
        if key not in grid:
            raise CampaignError("--only", f"unknown configuration {key!r}; allowed: {', '.join(grid)}")
    table = load_table(path)
    records = _read_json_list(records_path, "--records-from") if records_path else None
    todo = [] if no_run else [k for k in grid if (not only or k in only)
                              and not (missing and k in table["configurations"])]
    for key in todo:
        res, col, tau = grid[key]
        c0 = time.process_time()
        entry = hr.calibrate(res, col, tau)
        entry["cpu_s"] = time.process_time() - c0
        table["configurations"][key] = entry
        table["about"] = {
            "generated_by": "clog calibrate (solver.verification.hydrodynamic_radius.calibrate)",
            "method": (f"root of a_h(a + ΔR) = a by secant steps until a run measures |a_h − a| ≤ "
                       f"{hr.CALIBRATION_TOL_LU:g} δx, simple cubic array at c = {hr.CALIBRATION_C} "
                       "(Zick & Homsy 1982), a_h from the Sangani–Acrivos series scaled to the "
                       "table value; PSM B2 weighting, NEBB, linear ε, f64"),
            "units": "delta_R_lu, residual_lu, a_lu in lattice spacings δx",
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "commit": commit_with_dirty("solver"), "machine": machine_description(),
            "numba_threads": numba.get_num_threads(),
            "cpu_s_total": sum(e.get("cpu_s", 0.0) for e in table["configurations"].values()),
            "loadavg_at_write": "{:.2f} {:.2f} {:.2f}".format(*os.getloadavg()),
        }
        _write_json(path, table)
        click.echo(f"{key}: ΔR = {entry['delta_R_lu']:+.4f} δx ({len(entry['runs'])} runs, residual "
                   f"{entry['residual_lu']:+.1e} δx; K nominal {entry['K_nominal']:.4f}, calibrated "
                   f"{entry['K_calibrated']:.4f} vs {entry['K_reference']}; {entry['cpu_s']:.0f} CPU s)")
    missing_keys = [k for k in grid if k not in table["configurations"]]
    click.echo(f"table: {path} ({len(grid) - len(missing_keys)} of {len(grid)} configurations"
               + (f"; missing: {', '.join(missing_keys)}" if missing_keys else "") + ")")
    cross = None
    if crosscheck_path and (not no_run or not Path(crosscheck_path).exists()):
        from solver.verification.lbmpy_psm import crosscheck
        cross = [r.as_dict() for r in crosscheck()]
        _write_json(Path(crosscheck_path), cross)
        for r in cross:
            click.echo(f"{r['name']}: {r['note']}")
    elif crosscheck_path:
        cross = _read_json_list(crosscheck_path, "--crosscheck")
    if doc_path:
        from ..hydro_radius import render_page
        keep = ("zick_homsy", "figure3", "calibrated", "lbmpy")
        meta = {"command": "clog " + " ".join(sys.argv[1:]) if sys.argv[1:2] == ["calibrate"]
                else "clog calibrate",
                "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
                "commit": commit_with_dirty(".")}
        recs = [r for r in records or [] if any(k in r.get("name", "") for k in keep)]
        Path(doc_path).write_text(render_page(table, meta, cross, recs, records_path or ""),
                                  encoding="utf-8")
        click.echo(f"page: {doc_path}")


def _read_json_list(path, option):
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise CampaignError(option, f"{path}: not a readable JSON file ({exc})") from None
    if not (isinstance(data, list) and all(isinstance(r, dict) and "name" in r for r in data)):
        raise CampaignError(option, f"{path}: must be a list of records with a name")
    return data
