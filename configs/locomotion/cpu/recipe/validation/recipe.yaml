# A tilt per row without the reported episodes (issue 25, line 3b). The paper chooses beta per
# dataset; here each row's EDA configuration is chosen on validation episodes
# (`validation_episodes`: the same trained models, 10 other reset seeds per training seed) and
# reported on the table's own episodes. The five candidates are the nine-row EDA value
# configurations at table-100k.yaml's budget, fixed before this choice: the recipe (this file),
# matched tilt 0.25 (tilt.yaml), the lean kept at tilt 1 and 4 (lean-tilt.yaml) and the paper's
# recipe (paper.yaml). Best-of-n beside it as the bar. scripts/per_row_choice.py makes the choice.
include: ../table-100k.yaml
name: locomotion-cpu-recipe-validation-recipe
locomotion:
  methods: [best-of-n, eda-value]
  validation_episodes: true
