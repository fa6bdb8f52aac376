# The halfcheetah-medium-expert row of the locomotion table (table.yaml), all methods, three seeds.
include: table.yaml
name: locomotion-cpu-halfcheetah-medium-expert
datasets: [halfcheetah-medium-expert]
