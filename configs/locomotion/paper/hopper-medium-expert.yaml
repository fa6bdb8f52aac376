# hopper-medium-expert at the paper budget (base.yaml); EDA's beta from METHOD.md, Appendix E.
include: base.yaml
name: locomotion-paper-hopper-medium-expert
datasets: [hopper-medium-expert]
locomotion:
  align: {beta: 2.0}
