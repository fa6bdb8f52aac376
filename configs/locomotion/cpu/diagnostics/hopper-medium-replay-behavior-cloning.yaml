# Diagnostic for the hopper-medium-replay row, beside hopper-medium-replay-shuffled-labels.yaml:
# instead of aligning, the behavior BDM trained on for the alignment's 15 / 150 / 1500 steps at
# its rate (Adam 1e-4, fresh, constant) with its own denoising loss (M4) on the dataset. A
# gradient move of the alignment's size that should keep the behavior: if it ruins the plain
# samples too, any such move does; if not, the alignment's direction does.
include: ../table-base.yaml
name: locomotion-cpu-diagnostic-hopper-medium-replay-behavior-cloning
datasets: [hopper-medium-replay]
locomotion:
  methods: [eda-value]
  best_of: 1
  finetune: behavior-cloning
sweep:
  align.steps: [15, 150, 1500]
ablation: align.steps
