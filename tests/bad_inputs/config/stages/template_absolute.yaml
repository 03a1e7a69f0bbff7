name: template_absolute
inputs:
  instruction: {kind: text}
output: text
template: /etc/hostname
