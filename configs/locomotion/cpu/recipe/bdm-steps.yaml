# The recipe on a longer-trained behavior model (issue 25): every behavior model (the BDM and
# diffusion BC) 25,000 pretraining steps instead of the table's 5000. At 5000 steps the BDM
# scores about half of diffusion BC on hopper-medium (21.5 against 39.3 plain), at 25,000 as
# much (52.5 against 54.1, diagnostics/hopper-medium-bdm-steps.yaml). Question: does the
# recipe (matched_tilt 0.5, ema 0.995, 1500 steps) keep improving on the BDM when the BDM is
# trained as long as diffusion BC needs, and does it then reach diffusion BC? The critic is
# the table's (its key does not depend on the pretraining). hopper-medium-replay, where the
# critic ranks candidates the right way (best-of-4 above plain sampling); hopper-medium is the
# next row to add. 3 seeds x 10 episodes.
include: ../table-base.yaml
name: locomotion-cpu-recipe-bdm-steps
datasets: [hopper-medium-replay]
locomotion:
  methods: [diffusion-bc, best-of-n, eda-value]
  pretrain: {steps: 25000}
  align: {ema: 0.995, matched_tilt: 0.5}
sweep:
  best_of: [1, 4]
