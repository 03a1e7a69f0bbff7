name: typo
stagse:
  replan:
    uses: replan_plus
output: replan.output
