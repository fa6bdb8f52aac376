# The paper's recipe (../table.yaml: beta per dataset from METHOD.md, Appendix E, no average, the
# critic's Q as it is) for EDA value on the nine rows, at table-100k.yaml's stage budget: the
# same cached behavior models (Adam 3e-3, no dropout), IQL critics (100k steps) and alignment
# sets. 3 seeds x 10 episodes, best-of-4 by Q.
include: paper-table.yaml
name: locomotion-paper-recipe-100k
datasets: [halfcheetah-medium, halfcheetah-medium-replay, halfcheetah-medium-expert, hopper-medium, hopper-medium-replay, hopper-medium-expert, walker2d-medium, walker2d-medium-replay, walker2d-medium-expert]
locomotion:
  pretrain: {learning_rate: 0.003}
  net: {dropout: 0.0}
  critic: {steps: 100000}
