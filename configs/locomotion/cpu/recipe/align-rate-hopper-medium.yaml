# hopper-medium's BDM loses its plain score under random moves of the alignment's own
# per-parameter sizes (diagnostics/hopper-medium-moves-layer-norm.yaml: 28.1, and 29.6 at the
# anchor's, against 41.2), so the size of the move, not its direction, is what costs on this row.
# Hypothesis: at a quarter of the alignment's rate (Adam 2.5e-5 instead of 1e-4, table-layer-
# norm.yaml's recipe otherwise) the move is small enough for EDA value to keep at least its
# BDM's scores, plainly and at best-of-4. Refuted if it stays below on both means. 3 seeds.
include: ../table-layer-norm.yaml
name: locomotion-cpu-recipe-align-rate-hopper-medium
datasets: [hopper-medium]
locomotion:
  methods: [best-of-n, eda-value]
  align: {learning_rate: 0.000025}
sweep:
  best_of: [1, 4]
  eval_noise: [0, 1, 2, 3, 4]
