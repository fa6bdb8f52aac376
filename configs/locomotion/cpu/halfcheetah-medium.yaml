# The halfcheetah-medium row of the locomotion table (table.yaml), all methods, three seeds.
include: table.yaml
name: locomotion-cpu-halfcheetah-medium
datasets: [halfcheetah-medium]
