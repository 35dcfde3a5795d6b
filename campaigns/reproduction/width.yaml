# Claim 2 (width regions and w/d*; figure 13, §4.1): at constant G 8 MPa/m, so St = 0.105 (w/d / 1.8)²,
# 20 trials per width at φ̄ 0.36, full paper scene at the paper tier. No clogging at w/d 2.2 and 2.7
# (0 of 20); clogging at 2.4 and 2.6 (≥ 1 of 20, P < 0.95); w/d* = 2.6.
name: reproduction-width
description: "Claim 2: width regions at constant G 8 MPa/m, phi 0.36, 20 trials per width, paper scene and tier"
seed: 2023
trials: 20
scene:
  fidelity: paper
grid:
  w_d: [2.2, 2.4, 2.6, 2.7]
  G: 8.0e6
  phi: 0.36
