# The walker2d-medium row of the locomotion table (table.yaml), all methods, three seeds.
include: table.yaml
name: locomotion-cpu-walker2d-medium
datasets: [walker2d-medium]
