name: missing_template_file
inputs:
  instruction: {kind: text}
output: text
template: no_such_file.j2
