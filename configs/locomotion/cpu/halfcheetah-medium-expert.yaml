# The halfcheetah-medium-expert row of the locomotion table (table-base.yaml), all methods, three seeds.
include: table-base.yaml
name: locomotion-cpu-halfcheetah-medium-expert
datasets: [halfcheetah-medium-expert]
