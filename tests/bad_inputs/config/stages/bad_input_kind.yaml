name: bad_input_kind
inputs:
  instruction: {kind: text}
  picture: {kind: imgae}
output: text
template: template_ok.j2
