name: sandbox_escape
inputs:
  instruction: {kind: text}
output: text
template: sandbox_escape.j2
