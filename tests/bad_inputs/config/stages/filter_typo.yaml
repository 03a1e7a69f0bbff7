name: filter_typo
inputs:
  instruction: {kind: text}
output: text
template: filter_typo.j2
