# The walker2d-medium-expert row of the locomotion table (table.yaml), all methods, three seeds.
include: table.yaml
name: locomotion-cpu-walker2d-medium-expert
datasets: [walker2d-medium-expert]
