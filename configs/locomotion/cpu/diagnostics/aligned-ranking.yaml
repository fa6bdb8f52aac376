# Issue 25: why does best-of-4 on an aligned policy score below its plain samples? With the
# recipe and the critic's lean removed (recipe/remove-lean-rows.yaml: 25k-step BDM, IQL 20k),
# EDA value scores 17.2 plainly and 8.1 at best-of-4 on walker2d-medium-replay, while on
# hopper-medium-replay best-of-4 lifts it (20.8 to 50.3), as it lifts the BDM on both rows or
# leaves it (walker2d 10.8 and 9.9). Hypothesis: the critic ranks the aligned model's own
# candidates worse than the BDM's, so a second selection by it picks worse than a random one.
# Refuted if on walker2d the top-Q pick among EDA's candidates gains as much return over their
# mean as among the BDM's. critic_ranking.csv: per run, best-of-n's row (the alignment set's
# BDM candidates, the BDM continuing) and eda-value's (16 fresh samples of the aligned model on
# the same 64 dataset states, the aligned model continuing for 100 steps), labelled by the same
# lean-free Q. Best-of-4 runs only. 3 seeds.
include: ../recipe/remove-lean-rows.yaml
name: locomotion-cpu-diagnostic-aligned-ranking
datasets: [hopper-medium-replay, walker2d-medium-replay]
locomotion:
  critic_ranking: {states: 64, horizon: 100}
sweep:
  best_of: [4]
