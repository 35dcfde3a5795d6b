# Reference case at the standard tier (d/δx 8: realised w/d 1.75, a/d 0.125), full paper scene:
# a coarse P(φ̄) to see where this solver's clogging sets in (issue "reference case").
# seeds: point, so the ablation campaigns of campaigns/reference-case/ reuse these injection streams.
name: reference-case-standard
description: Reference case w/d 1.8 (realised 1.75), G 8 MPa/m, full paper scene, standard tier
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: standard
grid:
  w_d: 1.8
  G: 8.0e6
  phi: [0.07, 0.14, 0.21, 0.28]
