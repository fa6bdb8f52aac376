# halfcheetah-medium-replay at the paper budget (base.yaml); EDA's beta from METHOD.md, Appendix E.
include: base.yaml
name: locomotion-paper-halfcheetah-medium-replay
datasets: [halfcheetah-medium-replay]
locomotion:
  align: {beta: 0.2}
