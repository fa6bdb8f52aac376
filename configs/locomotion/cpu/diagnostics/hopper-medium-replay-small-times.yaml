# Diagnostic for the hopper-medium-replay row, after hopper-medium-replay-behavior-cloning.yaml:
# the aligner draws one diffusion time per state from U(0.001, 1) (METHOD.md), so at large times
# it fits energy differences among nearly pure noise, where sampling starts. The same value
# alignment with times drawn from U(0.001, max_time) for max_time 0.1 and 0.3, after 15 / 150 /
# 1500 steps, sampled plainly (best-of-1). If the BDM's plain samples then hold, the large
# times carry the harm.
include: ../table-base.yaml
name: locomotion-cpu-diagnostic-hopper-medium-replay-small-times
datasets: [hopper-medium-replay]
locomotion:
  methods: [eda-value]
  best_of: 1
sweep:
  align.max_time: [0.1, 0.3]
  align.steps: [15, 150, 1500]
