name: unknown_block
inputs:
  instruction: {kind: text}
output: text
template: unknown_block.j2
