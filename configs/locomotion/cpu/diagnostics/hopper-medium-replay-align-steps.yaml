# Diagnostic for the hopper-medium-replay row: EDA value after 1 to 1500 (the table's)
# alignment steps, sampled plainly (best-of-1). After one step the aligned copy is still the
# behavior BDM, so it must score what the BDM scores plainly (best-of-1 in
# hopper-medium-replay-best-of.yaml); the later points show where the score is lost.
include: ../table-base.yaml
name: locomotion-cpu-diagnostic-hopper-medium-replay-align-steps
datasets: [hopper-medium-replay]
locomotion:
  methods: [eda-value]
  best_of: 1
sweep:
  align.steps: [1, 15, 50, 150, 500, 1500]
ablation: align.steps
