name: image_in_system
inputs:
  image: {kind: image}
  instruction: {kind: text}
output: text
template: image_in_system.j2
