# Issue 12, clogging-level check of the tiers (stronger than issue 7's docs/tier-check.md): the
# mechanical reduced scene (h/d 3, l/d 8, two ridge pairs, St 0.3, w/d 1.8) stopped at D̄ 15, where
# the pilot (pilot-paper.yaml, paper tier, run to D̄ 40) put the paper tier's P near 0.5 at φ̄ 0.33
# (2 of 4 clogged by D̄ 15: at 10.1 and 14.3) and near 0.25 at φ̄ 0.22 (1 of 4, at 14.2). The same
# scene and seeds run at paper, standard and screening (this file: standard); 40 trials per tier and φ̄;
# `make tier-check-page` compares them (analysis.tiers: Fisher, Barnard, Newcombe intervals).
name: tier-check-v2-standard
description: Clogging-level check (issue 12), mechanical reduced scene w/d 1.8, D̄ 15, standard tier
seed: 1515
trials: 40
# the same injection stream at every tier, trial for trial
seeds: point
scene:
  fidelity: standard
  h_d: 3
  l_d: 8
  ridge:
    count: 2
  stop_D: 15
grid:
  w_d: 1.8
  St: 0.3
  phi: [0.33, 0.22]
