# The paper's reference case (figure 9c; issue "reference case"): w/d 1.8, G 8 MPa/m (St 0.105),
# mechanical (no DLVO), mu 1, the full paper scene (h/d 15, l/d 20, five ridges, D̄ 200, d 5 µm)
# at the paper tier (d/δx 10, BGK τ 1, f64). The paper's figure 9(c) shows five trials at
# φ̄ 0.07 that arrest before D̄ 200. Records are committed under records/reference-case-paper so a
# fresh clone resumes: clog run campaigns/reference-case/paper.yaml --store records/reference-case-paper
name: reference-case-paper
description: Reference case w/d 1.8, G 8 MPa/m, full paper scene at the paper tier
seed: 2019
trials: 4
scene:
  fidelity: paper
grid:
  w_d: 1.8
  G: 8.0e6
  phi: [0.07, 0.14]
