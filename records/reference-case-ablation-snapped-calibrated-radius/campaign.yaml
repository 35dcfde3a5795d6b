# Reference-case ablation "hydrodynamic radius" on the screening tier's snapped geometry: the
# screening numerics (d/δx 6, BGK τ 1, f64, halfway bounce-back: w/d 1.833, a/d 0.167) under
# fidelity custom, with particles mapped into the lattice at R + ΔR from the committed table
# (clogcampaign/data/hydrodynamic_radius.json), so the PSM sphere's drag matches Zick & Homsy;
# contacts, DLVO, injection, φ̄ and D̄ keep the physical radius. Paired trial by trial with the
# w/d 1.8 point of width-screening.yaml (seed 2019, seeds: point). The sub-grid-wall variant
# (ablation-calibrated-radius.yaml) is not run: sub-grid walls failed numerically in coupled
# trials (docs/design.md §4.8).
name: reference-case-ablation-snapped-calibrated-radius
description: Reference case ablation - calibrated hydrodynamic radius (screening numerics, snapped w/d 1.833), phi 0.14
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: custom
  resolution: 6
  collision: bgk
  tau: 1.0
  precision: f64
  hydrodynamic_radius: calibrated
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.14
