# The halfcheetah-medium-replay row of the locomotion table (table.yaml), all methods, three seeds.
include: table.yaml
name: locomotion-cpu-halfcheetah-medium-replay
datasets: [halfcheetah-medium-replay]
