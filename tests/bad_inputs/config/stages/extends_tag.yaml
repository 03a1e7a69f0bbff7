name: extends_tag
inputs:
  instruction: {kind: text}
output: text
template: extends_tag.j2
