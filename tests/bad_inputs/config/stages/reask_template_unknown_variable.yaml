name: reask_template_unknown_variable
inputs:
  instruction: {kind: text}
output: plan
template: template_ok.j2
reask_template: "Could not parse: {{ eror }}"
