name: template_syntax
inputs:
  instruction: {kind: text}
output: text
template: template_syntax.j2
