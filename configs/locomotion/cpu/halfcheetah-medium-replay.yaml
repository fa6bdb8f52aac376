# The halfcheetah-medium-replay row of the locomotion table (table-base.yaml), all methods, three seeds.
include: table-base.yaml
name: locomotion-cpu-halfcheetah-medium-replay
datasets: [halfcheetah-medium-replay]
