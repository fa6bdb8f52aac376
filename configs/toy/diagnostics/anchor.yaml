# Issue 25 on the toys, where the labels are exact energies: the quickstart's budget with the
# paper's alignment (anchor 0) and the anchor (R1, docs/robust-alignment.md) at weight 1, at the
# quickstart's beta 0.3 and at beta 1. Each record carries the aligned model's score-field move
# per diffusion-time bin next to the exact tilt's (score_move.csv).
include: ../quickstart.yaml
name: toy-diagnostic-anchor
sweep:
  align.beta: [0.3, 1.0]
  align.anchor: [0.0, 1.0]
