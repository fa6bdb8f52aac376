# hopper-medium-expert at the CPU budget (base.yaml); EDA's beta from METHOD.md, Appendix E.
include: base.yaml
name: locomotion-cpu-hopper-medium-expert
datasets: [hopper-medium-expert]
locomotion:
  align: {beta: 2.0}
