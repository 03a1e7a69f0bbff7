name: template_escapes_dotdot
inputs:
  instruction: {kind: text}
output: text
template: ../../../../README.md
