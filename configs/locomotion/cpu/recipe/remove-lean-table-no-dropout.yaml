# Issue 25, line 3b at the table's budget on the best 5000-step behavior models found:
# pretrained at Adam 3e-3 without the trunk's dropout (diagnostics/bdm-dropout.yaml: the BDM's
# plain average 21.1, diffusion BC's 25.8). EDA value with the recipe and the critic's lean
# removed, beside best-of-n from the same BDM, plain and best-of-4, on the table's eight rows
# (remove-lean-table-learning-rate.yaml is the same with dropout 0.1). The critics are the
# table's. 3 seeds x 10 episodes.
include: remove-lean-table-learning-rate.yaml
name: locomotion-cpu-recipe-remove-lean-table-no-dropout
locomotion:
  net: {dropout: 0.0}
