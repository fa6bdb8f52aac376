# QGPO's guidance scale (issue 28). QGPO tunes the scale per task; the recipe table uses 1.
# The energy model's cache key leaves the scale out, so this sweep only re-evaluates the
# data-efficiency rows' energies (10 % of the states labelled, the table's setting) at four
# scales, a grid chosen before any run. 3 seeds x 10 episodes. Picking the best scale per
# row from these scores tunes on the evaluation, as QGPO's paper does; the table keeps 1.
include: table-base.yaml
name: locomotion-cpu-recipe-qgpo-scale
datasets: [hopper-medium-replay, halfcheetah-medium-replay]
locomotion:
  methods: [qgpo]
sweep:
  qgpo.scale: [1.0, 2.0, 4.0, 8.0]
ablation: qgpo.scale
