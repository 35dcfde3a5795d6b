# Reference-case ablation "hydrodynamic radius": the screening tier's numerics (d/δx 6, BGK τ 1,
# f64) with sub-grid walls as ablation-subgrid.yaml, but particles mapped into the lattice with the
# calibrated radius R + ΔR (clogcampaign/data/hydrodynamic_radius.json), so their sphere-array drag
# matches Zick & Homsy (within 3 %) instead of the nominal PSM sphere's −26 % at c 0.125. Contacts,
# injection, φ̄ and D̄ keep the physical radius. A calibrated radius is refused under a named tier,
# hence fidelity: custom with the screening tier's numerics. The same seeds (seeds: point).
name: reference-case-ablation-calibrated-radius
description: Reference case ablation - calibrated hydrodynamic radius (d/δx 6, sub-grid walls), phi 0.14
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: custom
  resolution: 6
  collision: bgk
  tau: 1.0
  precision: f64
  walls: subgrid
  hydrodynamic_radius: calibrated
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.14
