#!/usr/bin/env python
"""The hydrodynamic force each particle of a running trial's checkpoint gets under this solver's
PSM sharing rule (mapping linear), under the paper's code's (mapping tclb) and under tclb with the
force split by ε share (tclb_split), from the same
state: one coupled LBM step each (solver.coupling.system.CoupledSystem.force_probe), the DEM
not stepped. Grouped by whether a particle is stationary (speed below the clog criterion's 1 %
of the channel's mean velocity) and by its contacts (neighbours within 1.02 d). docs/design.md
§8 item 12 quotes its output on a paper-tier deposit.

    NUMBA_NUM_THREADS=1 .venv/bin/python tools/sharing_rule_forces.py STORE [--json OUT]

STORE: a campaign store with one checkpoint (records/<store>/checkpoints/*.ckpt).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from clogcampaign.expand import trials                      # noqa: E402
from clogcampaign.models.lbm_dem import build_scene         # noqa: E402
from clogcampaign.spec import load_campaign                  # noqa: E402
from solver.trial import checkpoint as ck                   # noqa: E402
from solver.trial.run import Trial                          # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("store", type=Path)
    ap.add_argument("--json", type=Path)
    a = ap.parse_args()
    if not (a.store / "campaign.yaml").is_file():
        print(f"error: STORE: {a.store} is not a campaign store (no campaign.yaml)", file=sys.stderr)
        return 2
    spec, _ = load_campaign(a.store / "campaign.yaml")
    ckpts = sorted((a.store / "checkpoints").glob("*.ckpt"))
    found = [x for x in trials(spec) for c in ckpts if x.trial_id == c.stem]
    if len(ckpts) != 1 or len(found) != 1:
        print(f"error: STORE: {a.store} needs exactly one checkpoint of one of its trials "
              f"(it has {len(ckpts)})", file=sys.stderr)
        return 2
    (ckpt,), (t,) = ckpts, found
    tr = Trial(build_scene(spec, t.point.params), t.seed)
    tr.load_state_dict(ck.loads(ckpt.read_bytes()))
    s = tr.system.dem.state
    live = np.flatnonzero(s.alive)
    F = {rule: tr.system.force_probe(rule)[0] for rule in ("linear", "tclb", "tclb_split")}
    d, h = tr.d, tr.region.h
    pos = s.position[live].copy()
    pos[:, 1] %= h
    tree = cKDTree(pos - [pos[:, 0].min(), 0, pos[:, 2].min()] + [0, 0, 0],
                   boxsize=[np.ptp(pos[:, 0]) + 4 * d, h, np.ptp(pos[:, 2]) + 4 * d])
    contacts = np.array([len(tree.query_ball_point(p, 1.02 * d)) - 1 for p in
                         pos - [pos[:, 0].min(), 0, pos[:, 2].min()]])
    speed = np.linalg.norm(s.velocity[live], axis=1)
    v_mean = float(tr.v_ref)
    stationary = speed < tr.scene.v_stop_frac * v_mean
    import datetime as _dt
    from clogcampaign.provenance import code_version
    out = {"generated": {"command": "tools/sharing_rule_forces.py " + " ".join(sys.argv[1:]),
                         "utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
                         "code_version": code_version()},
           "store": str(a.store), "trial": t.trial, "params": t.point.params, "step": tr.step_no,
           "next_D": float(tr.next_D), "particles": int(len(live)),
           "groups": []}
    for name, m in (("stationary", stationary), ("moving", ~stationary)):
        for k, sel in (("0", contacts == 0), ("1", contacts == 1), ("2", contacts == 2),
                       (">=3", contacts >= 3)):
            sel = m & sel
            if not sel.any():
                continue
            fl, ft, fs = F["linear"][sel], F["tclb"][sel], F["tclb_split"][sel]
            out["groups"].append({
                "group": name, "contacts": k, "n": int(sel.sum()),
                "Fz_linear": float(fl[:, 2].sum()), "Fz_tclb": float(ft[:, 2].sum()),
                "Fz_ratio": float(ft[:, 2].sum() / fl[:, 2].sum()),
                "Fz_ratio_split": float(fs[:, 2].sum() / fl[:, 2].sum()),
                "F_ratio_median": float(np.median(np.linalg.norm(ft, axis=1)
                                                  / np.linalg.norm(fl, axis=1)))})
    # per particle, for the page's figure: lengths in d, speed in ⟨v⟩ nominal
    nl = np.linalg.norm(F["linear"], axis=1)
    out["particles_state"] = {
        "x_d": (s.position[live, 0] / d).round(4).tolist(),
        "y_d": (pos[:, 1] / d).round(4).tolist(),
        "z_d": (s.position[live, 2] / d).round(4).tolist(),
        "speed_v": (speed / v_mean).round(5).tolist(), "contacts": contacts.tolist(),
        "F_ratio_tclb": np.where(nl > 0, np.linalg.norm(F["tclb"], axis=1) / np.where(nl > 0, nl, 1),
                                 np.nan).round(5).tolist()}
    out["cell"] = {"x_hi_d": tr.x_hi / d, "h_d": h / d, "l_d": float(tr.scene.l_d),
                   "stationary_v": tr.scene.v_stop_frac,
                   "ridges_d": (np.asarray(tr.obstacles_si) / d).round(4).tolist()}
    out["Fz_ratio_all"] = float(F["tclb"][:, 2].sum() / F["linear"][:, 2].sum())
    out["Fz_ratio_all_split"] = float(F["tclb_split"][:, 2].sum() / F["linear"][:, 2].sum())
    print(f"{a.store} trial {t.trial} {t.point.params}: step {tr.step_no}, {len(live)} particles, "
          f"{int(stationary.sum())} stationary; Σ F_z tclb / linear {out['Fz_ratio_all']:.3f}, "
          f"tclb_split / linear {out['Fz_ratio_all_split']:.3f}")
    for g in out["groups"]:
        print(f"  {g['group']:10s} contacts {g['contacts']:>3s}: n {g['n']:4d}  Σ F_z linear "
              f"{g['Fz_linear']:+.3e} N, tclb {g['Fz_tclb']:+.3e} N, ratio {g['Fz_ratio']:.3f} "
              f"(tclb_split {g['Fz_ratio_split']:.3f}); "
              f"median |F| ratio {g['F_ratio_median']:.3f}")
    if a.json:
        a.json.write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
