name: reasks_out_of_range
inputs:
  instruction: {kind: text}
output: plan
template: template_ok.j2
reasks: 50
