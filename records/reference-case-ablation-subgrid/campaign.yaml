# Reference-case ablation baseline at the screening tier (d/δx 6) with sub-grid walls, so that the
# realised geometry is the paper's exactly (w/d 1.8, a/d 0.1, W_r 1.9 d) instead of the snapped
# 1.833 / 0.167 / 2 d of records/reference-case-width-screening. Full paper scene, φ̄ 0.14.
# Same seeds (seed 2019, seeds: point) as the width-screening w/d 1.8 point and as every other
# ablation-*.yaml, so each comparison is paired trial by trial.
name: reference-case-ablation-subgrid
description: Reference case at the screening tier with sub-grid walls (exact w/d 1.8, a/d 0.1), phi 0.14
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: screening
  walls: subgrid
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.14
