name: reask_template_private
inputs:
  instruction: {kind: text}
output: plan
template: template_ok.j2
reask_template: "{{ error.__class__.__mro__ }}"
