# The recipe at the table's budget (rows-1500.yaml) on hopper-medium-expert, plain and
# best-of-4: in the recipe table (table.yaml) EDA value scores 2.4 there against best-of-4's
# 11.9. Question: is it the alignment or the critic? If best-of-4 from the BDM already scores
# below plain sampling, the critic ranks this row's candidates backwards, as on hopper-medium.
# 3 seeds, the table's budget.
include: rows-1500.yaml
name: locomotion-cpu-recipe-hopper-medium-expert-plain
datasets: [hopper-medium-expert]
