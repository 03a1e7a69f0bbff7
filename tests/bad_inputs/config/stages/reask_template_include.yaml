name: reask_template_include
inputs:
  instruction: {kind: text}
output: plan
template: template_ok.j2
reask_template: "{% include 'x.j2' %}"
