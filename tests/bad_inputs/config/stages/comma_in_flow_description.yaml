name: comma_in_flow_description
inputs:
  instruction: {kind: text, description: the goal, as the user wrote it}
output: text
template: template_ok.j2
