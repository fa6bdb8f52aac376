# remove-lean-table-no-dropout-critic-steps.yaml on the table's two other rows, so that the
# eight-row average of line 3b has IQL 100k everywhere. 3 seeds x 10 episodes.
include: remove-lean-table-no-dropout-critic-steps.yaml
name: locomotion-cpu-recipe-remove-lean-table-no-dropout-critic-steps-rest
datasets: [halfcheetah-medium, walker2d-medium]
