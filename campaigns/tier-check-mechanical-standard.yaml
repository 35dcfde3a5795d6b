# Issue 7, clogging-level check of the fidelity tiers: the MECHANICAL reduced scene at the standard
# tier. The same scene runs at paper, standard and screening (tier-check-mechanical-*.yaml), and
# `python -m analysis.tiers runs/tier-check-mechanical-* ... --doc docs/tier-check.md` compares P.
# Reduced scene so that the paper tier is affordable at all: h/d = 3, l/d = 8 with 2 ridge pairs
# (the paper's 4 d pitch), D̄ = 10, St = 0.3 (3× the paper's 0.1, so 3× fewer LBM steps per D̄; a pilot at
# St = 0.5 clogged 0 of 6 at the screening tier, so P would be 0 at both φ̄). Injection region 0.8 d long, so
# the achieved φ̄ is quantised (about 0.11 per particle): 0.22 and 0.33 are 2 and 3 particles.
name: tier-check-mechanical-standard
description: Tier check (issue 7), mechanical reduced scene w/d 1.8, standard tier
seed: 7007
trials: 20
scene:
  fidelity: standard
  h_d: 3
  l_d: 8
  ridge:
    count: 2
  stop_D: 10
grid:
  w_d: 1.8
  St: 0.3
  phi: [0.33, 0.22]
