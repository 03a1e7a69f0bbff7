name: list
stages:
  - uses: look
  - uses: replan
output: replan.output
