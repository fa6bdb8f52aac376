# The walker2d-medium row of the locomotion table (table-base.yaml), all methods, three seeds.
include: table-base.yaml
name: locomotion-cpu-walker2d-medium
datasets: [walker2d-medium]
