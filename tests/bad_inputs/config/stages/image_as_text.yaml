name: image_as_text
inputs:
  image: {kind: image}
  images: {kind: images, required: false}
  instruction: {kind: text}
output: text
template: image_as_text.j2
