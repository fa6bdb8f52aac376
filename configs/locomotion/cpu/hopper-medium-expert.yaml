# The hopper-medium-expert row of the locomotion table (table-base.yaml), all methods, three seeds.
include: table-base.yaml
name: locomotion-cpu-hopper-medium-expert
datasets: [hopper-medium-expert]
