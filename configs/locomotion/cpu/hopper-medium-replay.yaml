# The hopper-medium-replay row of the locomotion table (table-base.yaml), all methods, three seeds.
include: table-base.yaml
name: locomotion-cpu-hopper-medium-replay
datasets: [hopper-medium-replay]
