# Diffusion-QL's policy (issue 28) beside the recipe table's methods on the two rows of the
# data-efficiency figure, whose critics and behavior models it shares (same cache keys as
# table.yaml's). Diffusion-QL: diffusion BC's net on a 5-step chain, BC loss + eta 1 x the IQL
# critic's normalised Q through the chain, 5000 steps x 256 (the behavior models' budget),
# best-of-4 by Q at evaluation. 3 seeds x 10 episodes.
include: table-base.yaml
name: locomotion-cpu-recipe-diffusion-ql
datasets: [hopper-medium-replay, halfcheetah-medium-replay]
locomotion:
  methods: [diffusion-bc, iql-awr, best-of-n, diffusion-ql, eda-value]
