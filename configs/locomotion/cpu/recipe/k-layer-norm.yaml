# Value (M7) against preference (M8) alignment over K (issue 25) with table-layer-norm.yaml's
# recipe: table.yaml's stages and EDA recipe (matched tilt 0.5, ema 0.995, the critic's lean
# removed) with the LayerNorm critic.
# On walker2d-medium-replay, where ablation-walker2d-medium-replay-k.yaml has the same sweep
# with the paper's recipe at the older budget. Evaluated as the table is, best-of-4 by Q,
# 3 seeds x 10 episodes. The BDMs and critics come from the table's and the diagnostics' cache,
# so the new stages are each K's alignment set and the two alignments.
include: ../table-layer-norm.yaml
name: locomotion-cpu-recipe-k-layer-norm
datasets: [walker2d-medium-replay]
locomotion:
  methods: [eda-value, eda-preference]
sweep:
  k: [4, 8, 16, 32]
ablation: k
