name: import_tag
inputs:
  instruction: {kind: text}
output: text
template: import_tag.j2
