# The halfcheetah-medium row of the locomotion table (table-base.yaml), all methods, three seeds.
include: table-base.yaml
name: locomotion-cpu-halfcheetah-medium
datasets: [halfcheetah-medium]
