# The hopper-medium-expert row of the locomotion table (table.yaml), all methods, three seeds.
include: table.yaml
name: locomotion-cpu-hopper-medium-expert
datasets: [hopper-medium-expert]
