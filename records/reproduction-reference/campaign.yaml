# Claim 1 (reference case; Di Vaira et al. 2023, figures 9, 12, 22): w/d 1.8, G 8 MPa/m (St 0.105),
# mechanical, mu 1, the full paper scene (h/d 15, l/d 20, five ridge pairs, D̄ 200, d 5 µm,
# ρp/ρf 3.5, water) at the paper tier. Figure 9(c) shows five trials at φ̄ 0.07 that arrest; the
# claim passes if ≥ 6 of 10 clog at φ̄ 0.07 (campaigns/reproduction/claims.yaml). The φ̄ sweep
# 0.02–0.20 gives φ̄5/φ̄95 with bootstrap CIs (and is the baseline of claim 3).
# For a cluster: clog run campaigns/reproduction/reference.yaml --store records/reproduction-reference \
#   --executor dask --slurm '{...}'
name: reproduction-reference
description: "Claim 1: reference case w/d 1.8, G 8 MPa/m, phi sweep 0.02-0.20, paper scene and tier"
seed: 2023
trials: 10
scene:
  fidelity: paper
grid:
  w_d: 1.8
  G: 8.0e6
  phi: [0.02, 0.04, 0.06, 0.07, 0.08, 0.10, 0.12, 0.14, 0.16, 0.18, 0.20]
