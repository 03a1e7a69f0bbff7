name: template_missing_variable
inputs:
  instruction: {kind: text}
  plan: {kind: plan}
output: text
template: template_missing_variable.j2
