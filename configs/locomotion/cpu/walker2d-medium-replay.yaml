# The walker2d-medium-replay row of the locomotion table (table-base.yaml), all methods, three seeds;
# the task of the second set of ablations (ablation-walker2d-medium-replay-*.yaml).
include: table-base.yaml
name: locomotion-cpu-walker2d-medium-replay
datasets: [walker2d-medium-replay]
