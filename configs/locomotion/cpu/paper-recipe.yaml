# The paper's recipe for EDA value (METHOD.md, Appendix E) at table.yaml's stage budget and on
# its cache, so that the two compare cell by cell: beta per dataset (table-base.yaml), no
# matched tilt, no weight average, and the critic's Q with its lean. Everything else (behavior
# models, critics, alignment sets, evaluation) is table.yaml's. Report: results/locomotion-table-paper-recipe/.
include: table.yaml
name: locomotion-table-paper-recipe
locomotion:
  methods: [eda-value]
  remove_critic_lean: false
  align: {matched_tilt: 0.0, ema: 0.0}
