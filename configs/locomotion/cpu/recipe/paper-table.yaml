# The paper's recipe (../table.yaml: beta per dataset from METHOD.md, Appendix E, no average)
# for EDA value on the nine rows, beside table.yaml's robust recipe. The models, critic and
# alignment sets are the same cached artifacts. 3 seeds x 10 episodes, best-of-4 by Q.
include: ../table.yaml
name: locomotion-paper-recipe
locomotion:
  methods: [eda-value]
