name: include_tag
inputs:
  instruction: {kind: text}
output: text
template: include_tag.j2
