# Issue 12, clogging-level check: second pilot at the paper tier. w/d 1.5 is realised exactly by
# every tier's lattice (15, 12 and 9 nodes at d/δx 10, 8, 6), so a tier comparison there measures the
# numerics without the width snap (a/d still snaps: 0.1, 0.125, 0.167). A narrower aperture should
# clog sooner than w/d 1.8, so D̄ 10 (issue 7's stop) may already give P in 0.3–0.7.
name: tier-check-v2-pilot-w15-paper
description: Clogging-level check pilot (issue 12), mechanical reduced scene w/d 1.5, paper tier, D̄ 10
seed: 1212
trials: 4
scene:
  fidelity: paper
  h_d: 3
  l_d: 8
  ridge:
    count: 2
  stop_D: 10
grid:
  w_d: 1.5
  St: 0.3
  phi: [0.22, 0.11]
