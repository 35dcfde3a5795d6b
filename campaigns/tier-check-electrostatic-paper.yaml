# Issue 7, clogging-level check of the fidelity tiers: the ELECTROSTATIC reduced scene
# (w/d = 2.4, Ad_w = 20, Ad_p = 1) at the paper tier; same reduced test cell as
# tier-check-mechanical-*.yaml (h/d = 3, l/d = 8, 2 ridge pairs, D̄ = 10, St = 0.3).
# Not piloted (see docs/tier-check.md for what was run): the φ̄ values are a guess at intermediate P.
name: tier-check-electrostatic-paper
description: Tier check (issue 7), electrostatic reduced scene w/d 2.4 Ad_w 20, paper tier
seed: 7008
trials: 20
scene:
  fidelity: paper
  h_d: 3
  l_d: 8
  ridge:
    count: 2
  stop_D: 10
grid:
  w_d: 2.4
  St: 0.3
  Ad_w: 20
  Ad_p: 1
  phi: [0.2, 0.1]
