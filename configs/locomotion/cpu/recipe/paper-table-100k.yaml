# The paper's recipe for EDA value on the nine rows at table-100k.yaml's stage budget, so that
# both columns share one budget and one cache (behavior models at Adam 3e-3 without dropout, IQL
# 100k, the same alignment sets): the recipe's three changes undone, i.e. beta per dataset from
# METHOD.md, Appendix E (../table.yaml), no matched tilt, no weight average, and the critic's Q as
# it is. 3 seeds x 10 episodes, best-of-4 by Q.
include: table-100k.yaml
name: locomotion-paper-recipe-100k
locomotion:
  methods: [eda-value]
  remove_critic_lean: false
  align: {matched_tilt: 0.0, ema: 0.0}
