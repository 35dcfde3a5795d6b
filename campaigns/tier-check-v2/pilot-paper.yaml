# Issue 12, clogging-level check: pilot at the paper tier to find a reduced scene and two φ̄ where
# the paper tier's P lies in 0.3–0.7. Issue 7's check (tier-check-mechanical-*.yaml) used the same
# scene to D̄ 10, where the paper tier clogged 0/20 at φ̄ 0.22 and 3/20 at 0.33, all three at
# D̄ 8.6–9.6, near the stop. Here the same scene runs to D̄ 40, so each trial also says whether it
# had clogged by D̄ 20 and 30 (its D̄ at clog), and the check's stop D̄ is read from these counts.
# New seeds (not issue 7's 7007), so the pilot does not reuse that check's trials.
name: tier-check-v2-pilot-paper
description: Clogging-level check pilot (issue 12), mechanical reduced scene w/d 1.8, paper tier, D̄ 40
seed: 1212
trials: 6
scene:
  fidelity: paper
  h_d: 3
  l_d: 8
  ridge:
    count: 2
  stop_D: 40
grid:
  w_d: 1.8
  St: 0.3
  phi: [0.33, 0.22]
