"""The reference-case page's section on the stand-alone arch-hold study: the records of
``clog verify --only dem --json`` (solver/verification/arch_hold.py) as a table."""
from __future__ import annotations

import math

from .tiers import fmt_number



def arch_rows(records: list[dict]) -> list[str]:
    """The arch-hold records of ``clog verify --only dem --json`` as markdown table rows."""
    rows = [r for r in records if str(r.get("name", "")).startswith("dem_arch_")]
    if not rows:
        return ["No arch-hold records in the verification JSON."]
    L = ["| case | geometry | μ | configuration | load (F_St) | outcome | downstream displacement (d) | "
         "A–B slip ratio while failing | expected | as expected |",
         "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        d = r.get("details", {})
        cap = d.get("capture_offset_d", math.nan)
        cap = "none" if cap is None or (isinstance(cap, float) and math.isnan(cap)) else f"±{cap:.3f} d"
        L.append(f"| {r['name']} | W_r {d.get('Wr_d', math.nan):.3f} d, a {d.get('a_d', math.nan):.3f} d, "
                 f"capture {cap} | "
                 f"{d.get('mu', math.nan):g} | {d.get('config', '?')}"
                 f"{' offset ' + format(d.get('offset_d', 0), 'g') + ' d' if d.get('config') == 'single' else ''} | "
                 f"{d.get('load_F_St', math.nan):g} | {d.get('outcome', '?')} | "
                 f"{fmt_number(r.get('value', math.nan), 3)} | {fmt_number(d.get('slip_ratio', math.nan), 3)} | "
                 f"{d.get('expected', '?')} | {'yes' if r.get('passed') else 'NO'} |")
    return L


def arch_hold_section(arch: list[dict] | None) -> list[str]:
    """The section: its explanation and the table, or a line saying how to include it."""
    L = ["## Does a two-particle arch hold? (stand-alone DEM)", ""]
    if arch is None:
        return L + ["Not included: run with `--arch-json` (from `clog verify --only dem --json FILE`)."]
    L += ["Cases of `solver/verification/arch_hold.py`: two particles at the upstream corner of a ridge "
          "pair in each tier's realised geometry, a constant streamwise load with a linear drag standing in "
          "for the fluid, Hertz + tangential history + Coulomb contacts. *line*: a row of such pairs "
          "touching along y (periodic); *single*: one pair, B displaced spanwise by the offset. "
          "The capture cross-section of the two-particle arch (the largest spanwise offset at which two "
          "wall-riding spheres touch) is √(1 − (W_r/d − 1)²).", ""]
    return L + arch_rows(arch)
