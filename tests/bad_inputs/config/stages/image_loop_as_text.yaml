name: image_loop_as_text
inputs:
  images: {kind: images}
output: text
template: image_loop_as_text.j2
