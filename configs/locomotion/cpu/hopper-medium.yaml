# The hopper-medium row of the locomotion table (table.yaml), all methods, three seeds.
include: table.yaml
name: locomotion-cpu-hopper-medium
datasets: [hopper-medium]
