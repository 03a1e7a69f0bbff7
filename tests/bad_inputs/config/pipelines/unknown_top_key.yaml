name: typo
stagse:
  replan:
    uses: replan
output: replan.output
