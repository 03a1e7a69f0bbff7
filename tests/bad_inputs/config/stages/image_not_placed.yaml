name: image_not_placed
inputs:
  image: {kind: image}
  instruction: {kind: text}
output: text
template: image_not_placed.j2
