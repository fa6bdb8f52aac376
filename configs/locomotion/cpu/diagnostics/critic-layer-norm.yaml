# Diagnostic for issue 25's table line: can a critic with LayerNorm in its Q networks rank the
# BDM's candidates where table.yaml's critic cannot? On hopper-medium and hopper-medium-expert
# best-of-4 by table.yaml's critic scores below plain sampling from the same BDM (29.2 against
# 41.2, 36.4 against 38.6), and EDA follows it (shuffled-labels-table.yaml: the harm is the
# labels). LayerNorm bounds how far Q can grow away from the data's actions (Ball et al. 2023),
# the extrapolation a pick among off-data candidates reads. Everything is table.yaml's but the
# critic (IQL 100k steps, the same data and seeds); the BDMs come from its cache. Refuted if
# best-of-4 by the new critic stays below plain sampling on both rows.
include: ../table.yaml
name: locomotion-cpu-diagnostic-critic-layer-norm
datasets: [hopper-medium, hopper-medium-expert]
locomotion:
  critic_layer_norm: true
  methods: [best-of-n, eda-value]
