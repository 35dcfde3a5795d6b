# Claim 3 (high-St branch; figure 16): St raised to 0.84 through the particle diameter, d = 10 µm, at
# G 8 MPa/m and w/d 1.8 (every length scales with d: h/d, l/d, ridges and D̄ are the paper's).
# φ̄5 should lie above the reference case's φ̄5 (campaigns/reproduction/reference.yaml) beyond both
# bootstrap CIs. d is a grid knob (not a scene key), so the scene stays the paper's.
name: reproduction-high-st
description: "Claim 3: high-St branch, d 10 um (St 0.84) at G 8 MPa/m, w/d 1.8, paper scene and tier"
seed: 2023
trials: 10
scene:
  fidelity: paper
grid:
  w_d: 1.8
  G: 8.0e6
  d: 1.0e-5
  phi: {start: 0.04, stop: 0.36, step: 0.04}
