# hopper-medium at the CPU budget (base.yaml); EDA's beta from METHOD.md, Appendix E.
include: base.yaml
name: locomotion-cpu-hopper-medium
datasets: [hopper-medium]
locomotion:
  align: {beta: 0.2}
