# The hopper-medium-replay row of the locomotion table (table.yaml), all methods, three seeds.
include: table.yaml
name: locomotion-cpu-hopper-medium-replay
datasets: [hopper-medium-replay]
