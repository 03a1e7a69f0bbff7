name: unknown_spec_key
inputs:
  instruction: {kind: text}
output: plan
template: template_ok.j2
reask: 3
