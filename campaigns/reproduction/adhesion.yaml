# Claim 4 (strong wall adhesion; figure 18a): w/d 1.8, A132 18.7e-21 J (particle–wall), A131 10e-21 J
# (particle–particle), G 2 MPa/m, so Ad_w ≈ 37 and St ≈ 0.026. P ≥ 0.95 at φ̄ 0.01: ≥ 18 of 20 clog.
# Full paper scene at the paper tier. Note: from these Hamaker constants `clog plan` derives Ad_w 67.3 and
# Ad_p 16.9 (this project's Ad definitions), not the Ad_w ≈ 37 the claim quotes; the physical inputs are
# kept as stated and the difference is reported, not tuned away.
name: reproduction-adhesion
description: "Claim 4: strong wall adhesion A132 18.7e-21 J, A131 10e-21 J, G 2 MPa/m, w/d 1.8, phi 0.01"
seed: 2023
trials: 20
scene:
  fidelity: paper
grid:
  w_d: 1.8
  G: 2.0e6
  A132: 18.7e-21
  A131: 10.0e-21
  phi: 0.01
