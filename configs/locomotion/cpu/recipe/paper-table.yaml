# The paper's recipe (../table.yaml: beta per dataset from METHOD.md, Appendix E, no average)
# for EDA value on the nine rows, beside table.yaml's robust recipe. The models, critic and
# alignment sets are the same cached artifacts. 3 seeds x 10 episodes, best-of-4 by Q.
include: ../table-base.yaml
# Eight of the nine rows: halfcheetah-medium-expert did not fit session 16 and is the next to add.
datasets: [halfcheetah-medium, halfcheetah-medium-replay, hopper-medium, hopper-medium-replay, hopper-medium-expert, walker2d-medium, walker2d-medium-replay, walker2d-medium-expert]
name: locomotion-paper-recipe
locomotion:
  methods: [eda-value]
