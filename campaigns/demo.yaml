# The `make run` demo: a real LBM–DEM campaign at the SCREENING tier (d/δx = 6, BGK τ = 1, f64) in
# a REDUCED SCENE (h/d = 6, l/d = 12 with 3 ridge pairs at the paper's 4 d pitch, D̄ = 50 instead of
# 200; St = 0.3 so that a D̄ costs 3× fewer LBM steps than at the paper's St = 0.1). Its dataset
# and report say "screening fidelity, reduced scene";
# do not read its numbers as the paper's (see README, "Verification", for the known errors).
# w/d = 1.8 (the paper's most clog-prone width) at three solid fractions, three trials each:
# measured on the 2-core machine, 9 trials in about 4 minutes with --workers 2 (after compile);
# in a probe of this scene, φ̄ = 0.36 clogged 2 of 2 and φ̄ = 0.25 1 of 2 before D̄ = 50.
name: demo
description: Screening-tier, reduced-scene LBM-DEM demo - clogging probability against phi at w/d = 1.8
seed: 2023
trials: 3
scene:
  h_d: 6
  l_d: 12
  ridge:
    count: 3
  stop_D: 50
  fidelity: screening        # d/δx 6, BGK τ 1, f64 (solver.fidelity.TIERS)
grid:
  w_d: 1.8
  phi: [0.12, 0.24, 0.36]
  St: 0.3
