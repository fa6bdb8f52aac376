# Diagnostic for the hopper-medium row: is the behavior BDM's budget (5000 pretraining steps)
# why best-of-N by Q and EDA fall below the behavior model? With 5000 steps the BDM's plain
# samples score 21.5 against diffusion BC's 39.3, and best-of-N by Q gets worse as N grows
# (21.5, 17.2, 10.3 at N = 1, 4, 16), as if Q preferred the candidates that lie off the data.
# Pretrains 5x longer and reruns what depends on the behavior model, with plain sampling
# (best_of 1) beside the table's best-of-4; the critics are the table's cached ones.
include: ../table-base.yaml
name: locomotion-cpu-diagnostic-hopper-medium-bdm-steps
datasets: [hopper-medium]
locomotion:
  methods: [diffusion-bc, best-of-n, eda-value]
sweep:
  pretrain.steps: [5000, 25000]
  best_of: [1, 4]
ablation: pretrain.steps
