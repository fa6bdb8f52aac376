# halfcheetah-medium-expert at the paper budget (base.yaml); EDA's beta from METHOD.md, Appendix E.
include: base.yaml
name: locomotion-paper-halfcheetah-medium-expert
datasets: [halfcheetah-medium-expert]
locomotion:
  align: {beta: 2.0}
