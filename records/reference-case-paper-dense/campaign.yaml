# The reference case at the paper tier, phi 0.14 alone (issue "reference case"). The same scene,
# seed and trial identities as paper.yaml's phi 0.14 point (a trial's identity and seed do not
# depend on the campaign's name or its other points), so these trials can run first in a session
# that has time for only one or two paper-tier trials (~2.35 h each on one thread; a trial that
# clogs stops early). Records: records/reference-case-paper-dense.
name: reference-case-paper-dense
description: Reference case w/d 1.8, G 8 MPa/m, phi 0.14, full paper scene at the paper tier
seed: 2019
trials: 4
scene:
  fidelity: paper
grid:
  w_d: 1.8
  G: 8.0e6
  phi: [0.14]
