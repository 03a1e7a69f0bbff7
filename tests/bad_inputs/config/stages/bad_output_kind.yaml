name: bad_output_kind
inputs:
  instruction: {kind: text}
output: plna
template: template_ok.j2
