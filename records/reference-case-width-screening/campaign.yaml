# Reference-case ablation "realised width" at the screening tier (d/δx 6), full paper scene,
# φ̄ 0.14: w/d 1.8 snaps to 11 nodes (w/d 1.833, a/d 0.167, recess-to-recess W_r = w + a =
# exactly 2 d, where two wall-riding particles touch only when exactly side by side), w/d 1.7 snaps
# to 10 nodes (w/d 1.667, W_r 1.833 d; a two-particle arch forms for spanwise offsets up to
# 0.55 d). Same seeds for both widths (seeds: point).
name: reference-case-width-screening
description: Reference case ablation - realised width at the screening tier (w/d 1.833 vs 1.667), phi 0.14
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: screening
grid:
  w_d: [1.8, 1.7]
  G: 8.0e6
  phi: 0.14
